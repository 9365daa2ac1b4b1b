# naostack-lola-sim: the LoLA simulator's models (sim/lola). DESIGN.md §6 has the LoLA facts.
socket_path: /tmp/robocup        # LoLA's socket on a NAO V6
period_ms: 12.0                  # LoLA sends one sensor frame every 12 ms (83 Hz)
battery_order: charge,status,current,temperature   # wire order of Battery (B-Human/HULKs/HTWK)
sonar_max_m: 5.0                 # what the sonar reports without an echo
battery_start: 1.0               # charge at start, 0..1
battery_drain_per_s: 0.000278    # about one hour from full at rest (1/3600), more with current
ambient_c: 30.0                  # joint and battery start temperature
joint_response: 0.3              # share of the position error a joint removes per cycle at stiffness 1
heat_c_per_a2s: 0.05             # joint heating per A^2 per second (I^2 R)
cool_per_s: 0.002                # Newton cooling towards ambient, per second
noise: 0.0                       # sensor noise scale, 0: deterministic frames
seed: 1                          # noise seed
cpu: -1                          # pin the serving thread to this CPU (-1: any CPU)
realtime_priority: 0             # SCHED_FIFO priority of the serving thread (LoLA is real-time on the robot); 0: normal
