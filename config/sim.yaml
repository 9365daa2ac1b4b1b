# naostack-sim (node "sim"): the simulated NAO. Every key is read; overlays may change them.
scenario: empty_field        # config/scenarios/<name>.yaml, or a path to a scenario file
loop: true                   # restart the scenario after its duration_s
ground_truth: true           # publish sim/ground_truth per image
camera:
  rate_hz: 30.0              # per camera; NAO V6 cameras run 30 Hz (DESIGN §6)
  upper: true                # publish nao/camera/upper
  lower: true                # publish nao/camera/lower
odometry:
  rate_hz: 83.333            # one per LoLA cycle (12 ms, DESIGN §6)
  drift_scale_x: 0.05        # walking odometry overestimates forward motion by 5 %
  drift_scale_y: 0.08        # and sideways motion by 8 %
  drift_scale_theta: 0.03    # rotation error 3 %
  drift_theta_per_m: 0.02    # heading drift, rad per metre walked
sonar:                       # a NAO V6 through LoLA: one distance (the first echo) per side
  min_m: 0.2                 # nearer echoes read as this (Aldebaran, NAO V5/V6: no distance under 0.20 m)
  max_m: 5.0                 # no echo reads as this
  noise_sigma_m: 0.01        # measurement noise (Aldebaran: resolution 1-4 cm)
  z_m: 0.06                  # cone origins above the torso origin (Aldebaran: transducers at 50.9 and 69.8 mm)
  tilt_deg: 2.5              # cone axes below horizontal (Aldebaran: transducers tilted 15 deg down, 10 deg up)
  vertical_opening_deg: 60.0  # Aldebaran: "effective cone 60 deg"; obstacles and own arms inside it echo
  update_frames: 8           # a measurement every 8 LoLA frames (~10 Hz), LoLA repeats it in between (estimate)
  dropout_probability: 0.05  # no echo at all, reads max_m (estimate)
  crosstalk_probability: 0.1  # a receiver hears the other side's transmitter off its obstacle (estimate)
  arm_probability: 0.8       # an own arm inside a cone echoes (estimate; arms are close, strong reflectors)
  floor:
    # The floor echoes from 14.5 deg below the axis (17 deg below horizontal with the tilt): a
    # robot in the walking stand (torso 0.317 m up) hears it at 1.29 m, "larger than 1.2 m" (§2.1);
    # each degree of forward torso pitch brings it about 7 cm nearer. Estimates.
    probability: 0.3         # per measurement when nothing nearer echoes, upright (§2.1: "sometimes")
    certain_deg: 25.0        # the steeper the floor is hit, the stronger its echo: always from 25 deg down on
    edge_deg: 14.5
    noise_sigma_m: 0.05      # carpet: a diffuse, spread-out echo
    max_range_m: 3.0         # farther floor hits are too weak to be heard
  left:                      # cones of B-Human 2013 (DESIGN §6)
    x_m: 0.0507
    y_m: 0.03785
    heading_deg: 22.5        # left transducer axis, rotated outwards
    opening_deg: 90.0
  right:
    x_m: 0.0507
    y_m: -0.03785
    heading_deg: -22.5
    opening_deg: 90.0
lola:
  enabled: true              # serve a LoLA socket with the embedded LoLA simulator
  socket: /tmp/robocup       # LoLA's path on the NAO
  # SCHED_FIFO priority of the serving thread: LoLA is real-time on the robot, above hal_nao's
  # cycle (config/hal_nao.yaml: 50), so the renderers cannot delay a frame. Where not permitted:
  # a warning and normal scheduling. 0: normal scheduling.
  realtime_priority: 60
