# hal_nao: the LoLA bridge (hal_nao/). LoLA facts in DESIGN.md §6.
socket_path: /tmp/robocup              # LoLA's Unix socket on the NAO V6
battery_order: charge,status,current,temperature  # Battery wire order: B-Human/HULKs/HTWK (default) or
                                       # charge,current,status,temperature (nao_lola, the documentation)
cycle_ms: 12.0                         # LoLA's cycle (83 Hz)
lost_frame_gap_cycles: 1.5             # a gap over 1.5 cycles between frames starts a count of lost frames:
                                       # LoLA's cycles until its cadence is back, minus the frames that came
body_disconnect_ms: 100.0              # no frame for over 100 ms: the body is disconnected
silence_reconnect_ms: 1000.0           # no frame this long: close the socket and reconnect
partial_frame_timeout_ms: 3.0          # rest of a started frame missing this long: truncated frame
backoff_initial_ms: 50.0               # first reconnect delay, doubled after each failure
backoff_max_ms: 2000.0                 # longest reconnect delay
realtime_priority: 50                  # SCHED_FIFO priority of the cycle thread (0: normal scheduling)
cycle_cpu: -1                          # pin the cycle thread to this CPU (-1: any CPU)
lock_memory: true                      # mlockall so the cycle never page-faults
status_period_s: 1.0                   # nao/hal_status period
safety:
  hold_after_cycles: 3                 # frames without a fresh joint command before holding
  sit_after_s: 1.0                     # commanding side gone this long: sit down
  sit_duration_s: 2.0                  # interpolation to the sitting pose ("about 2 s")
  hold_stiffness: 0.3                  # low stiffness while holding the measured positions
  sit_stiffness: 0.6                   # stiffness while moving to the sitting pose
  # Sitting pose, LoLA joint order (HeadYaw .. RHand), radians: arms on the thighs, legs folded.
  sit_pose_rad: [0.0, 0.0,
                 0.9, 0.1, -1.4, -0.9, 0.0,
                 0.0, 0.0, -0.87, 2.11, -1.2, 0.0,
                 0.0, -0.87, 2.11, -1.2, 0.0,
                 0.9, -0.1, 1.4, 0.9, 0.0,
                 0.0, 0.0]
  eye_rgb: [1.0, 0.0, 0.0]             # both eyes while sitting down and limp: red
