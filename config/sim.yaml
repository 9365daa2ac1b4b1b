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
sonar:                       # cones of B-Human 2013 (DESIGN §6); LoLA gives one distance per side
  min_m: 0.2                 # nearer echoes read as this
  max_m: 5.0                 # no echo reads as this
  noise_sigma_m: 0.01        # measurement noise
  left:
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
