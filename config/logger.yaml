# logger (paper §4, DESIGN.md §4 "Logging"): real-time logging with images.
directory: /tmp/naostack-logs   # where log files go (on the robot: the data partition)
file: ""                        # fixed file name (absolute, or inside directory); "": <robot>_<UTC time>.nlog
buffer_mb: 600                  # §4.1: in-memory buffer ("a large buffer (600MB)")
block_kb: 1024                  # uncompressed record bytes per Snappy block (§4.1 compresses before writing)
max_record_kb: 1024             # larger samples are dropped and counted (a full image is 600 KiB)
flush_interval_s: 1.0           # a partly filled block is written after this long: at most this much lost on a crash
sync_interval_s: 5.0            # fdatasync period, for power loss (SIGKILL loses nothing written); 0: never
stats_interval_s: 1.0           # per-topic received/dropped/logged counters into the log
throttle_mbps: 0                # deliberately slow writer in MB/s (tests, benchmarks); 0: as fast as the disk
idle_priority: true             # §4.1 writer "non-real time": SCHED_IDLE, else nice 19
reader_profile: logging         # best effort, matches every writer and never slows one (DESIGN.md §5)
# Topics logged as they arrive (DESIGN.md §4). nao/thumbnail and nao/logger_status are the
# logger's own outputs: thumbnails of every frame are logged from the inside.
topics: [nao/sensors, nao/joint_command, nao/leds, nao/odometry, nao/field_boundary, nao/field_color, nao/visual_obstacles,
         nao/us_obstacles, nao/obstacle_model, nao/hal_status, nao/camera_status, nao/service_status, team/health, game/state,
         sim/ground_truth]
cameras: [nao/camera/upper, nao/camera/lower]  # logged as thumbnails (§4.2)
thumbnail:
  block_x: 8                    # §4.2: blocks of 8x8 macro-pixels (16x8 camera pixels)
  block_y: 8
  publish_hz: 2                 # nao/thumbnail for the monitor (DESIGN.md §4: 2-10 Hz); 0: off
full_image_hz: 0                # full camera images as well, per camera; 0: thumbnails only
game_state:
  gate: true                    # once game/state is heard, log only in the states below
  log_states: [ready, set, playing]
