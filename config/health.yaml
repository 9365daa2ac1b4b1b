# health node (services/health): robot health to the team laptop, paper §5.2 ("robot health ...
# battery power, joint temperatures, CPU temperature, or the frame rates of our two main
# processes ... to identify potential problems before the robot starts to underperform").
# The paper gives no numbers for these; defaults are NAO V6 operating limits and are per robot
# overlays (--overlay DIR with DIR/health.yaml).

period_s: 1.0            # team/health period: 1 Hz (DESIGN.md §4)
# Team and player number: the robot's identity (nao/identity, config/identity.yaml), not here.

system:
  # NAO V6 (Atom E3845): CPU package temperature; a hwmon temp*_input works the same way.
  cpu_temperature_path: /sys/class/thermal/thermal_zone0/temp
  cpu_temperature_scale: 0.001   # sysfs gives millidegrees Celsius
  loadavg_path: /proc/loadavg
  meminfo_path: /proc/meminfo

battery:
  # How "charging" is read from LoLA's Battery values: "status" tests a bit of the status word,
  # "current" compares the battery current (positive while charging) with a threshold.
  charging_from: status
  charging_status_mask: 128      # bit 7 of the status word: charging flag
  charging_current_a: 0.05       # used when charging_from is current

thresholds:
  battery_low: 0.2               # charge below 20 % (and not charging): plan a replacement
  joint_hot_c: 75.0              # NAO joints reduce stiffness from about 75-80 deg C
  cpu_hot_c: 85.0                # Atom E3845 throttles near 90-100 deg C
  lost_frames_max: 5             # more lost LoLA frames than this within the window ...
  lost_frames_window_s: 10.0     # ... (or any body disconnect): lost_frames
  camera_dropped_max: 3          # more camera frames lost by the drivers than this within the window,
                                 # a camera enabled but not streaming, or nao/camera_status silent: camera
  logger_fill_max: 0.9           # logger buffer (paper §4.1) fuller than 90 %, or dropping: logger
  sensors_timeout_s: 1.0         # no nao/sensors frame for 1 s: no_sensors (hal_nao down)
  status_timeout_s: 3.0          # a node silent on nao/service_status for 3 s is dropped
  # frame_rate_low when the node publishing one of these topics reports less than its minimum:
  # LoLA 83 Hz and both cameras 30 Hz (the paper's motion and cognition processes).
  rate_topics: [nao/sensors, nao/camera/upper, nao/camera/lower]
  rate_min_hz: [75.0, 25.0, 25.0]

fall:
  fallen_angle_rad: 0.8          # torso tilt beyond about 46 deg: lying
  upright_angle_rad: 0.35        # below about 20 deg: up again (hysteresis, one count per fall)
  min_fallen_s: 0.3              # tilt held this long, so a lean while kicking is not a fall

launcher:
  # nao/launcher_status (deploy/, 1 Hz): restarts and the processes that are not ready. Without a
  # launcher (services started by hand) there is no status and none of these warn.
  restarts_max: 1                # more than 1 restart (all processes) within the window: restarts
  restarts_window_s: 60.0        # 1..3600 s; the launcher itself gives up after 5 restarts in 60 s
  timeout_s: 3.0                 # 1.5..60 s; a launcher silent this long: launcher_lost

leds:
  enabled: false                 # true: ears show battery, eyes the warnings (sets every LED)
