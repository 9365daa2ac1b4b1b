# obstacle_model (services/obstacle_model): sonar, vision, foot bumpers and arm contact fused into
# tracked obstacles (paper §2: the NAO perceives obstacles "visually, through ultrasound, with its
# foot bumpers, and with its arms"; "we use all of these methods"). The paper gives no numbers for
# the fusion; these are starting values, commented with their reason.

publish_period_ms: 12        # nao/obstacle_model at the LoLA rate, 83 Hz (DESIGN.md §4)

tracking:
  association_distance_m: 0.5   # a measurement joins the nearest track this close (about a robot's size)
  merge_distance_m: 0.3         # tracks closer than a robot's width (0.4 m, DESIGN §6) become one
  forget_after_s: 2.0           # forgotten when unseen this long (as the sonar grid forgets, §2.1: 2 s)
  max_position_sigma_m: 1.0     # forgotten when more uncertain than this
  accel_noise_mps2: 0.5         # constant-velocity model: walking robots change speed slowly
  initial_velocity_sigma_mps: 0.5  # NAOs walk at most about 0.3-0.5 m/s

velocity:
  min_updates: 6                # velocity reported ("if known") after this many updates ...
  min_span_s: 0.3               # ... over at least this long ...
  max_sigma_mps: 0.25           # ... and once it is this certain

vision:
  distance_sigma_ratio: 0.1     # foot-point distance error: 10 % of the distance (issue 7 acceptance)
  min_sigma_m: 0.05
  bearing_sigma_rad: 0.05       # bearing is much better than distance in an image

sonar:
  min_sigma_m: 0.1              # added to the cluster covariance of nao/us_obstacles (cell size, echo arc)

bumper:
  threshold: 0.5                # LoLA touch value that counts as pressed (bumpers are 0 or 1)
  min_frames: 2                 # pressed in this many consecutive frames (24 ms debounce)
  x_m: 0.15                     # obstacle just ahead of the toes (NAO V6 foot ~0.16 m, ankle at x 0) ...
  y_m: 0.05                     # ... of the left (+y) or right (-y) foot (hip offset 50 mm)
  sigma_m: 0.08

arm:
  delay_s: 0.036                # joints follow a command about 3 LoLA cycles later
  window_frames: 8              # mean shoulder pitch error over 8 frames (~0.1 s)
  error_threshold_rad: 0.2      # about 11 deg: more than walking arm swing deviates
  min_stiffness: 0.3            # a limp arm hangs wherever: no contact then
  command_timeout_s: 0.1        # no nao/joint_command for this long: no arm contact
  x_m: 0.15                     # obstacle ahead (arm pushed back) or behind (pushed forward) ...
  y_m: 0.2                      # ... beside the left (+y) or right (-y) shoulder (shoulders at ±0.1 m)
  sigma_m: 0.15
