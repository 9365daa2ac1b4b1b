# team_comm (services/team_comm): SPL team messages and their budget (issue 18, DESIGN.md §6,
# docs/team-messages.md). SPL 2024/2025 (GameController3 Champions Cup): 1200 messages per team
# per game, +60 per minute of added time, counted in STANDBY, READY, SET and PLAYING; halves of
# 10 min; READY after STANDBY delayed 45 s; a kick-off's READY at most 45 s.

budget:
  reserve: 60                # messages never planned (state lag of up to ~0.5 s at each of ~6 transitions x 7 robots, estimate errors)
  half_s: 600                # 10 min halves
  kickoff_s: 60              # counted but not on the clock per kick-off: READY up to 45 s + SET (estimate, high)
  goals_per_half: 4          # kick-offs after goals planned for per half (estimate, high; unplanned budget comes back as the game runs)
  overtime_halves: 0         # 2024/2025 SPL: a drawn play-off game goes to the penalty shoot-out, no extra halves
  overtime_half_s: 300       # if a competition plays extra halves: their length
  shootout_s: 0              # GameController3 does not count team messages in the penalty shoot-out phase
  min_horizon_s: 10          # the counted time still to come is never taken as less (the end of a half spends what is left)
  min_period_s: 0.5          # never more than 2 messages per second per robot
  heartbeat_period_s: 15     # a robot with nothing new says so this often (slower, if its share is)
  uncounted_period_s: 1.0    # INITIAL, FINISHED, no GameController: not counted, once a second (teammates and the monitor see the robot)
  gc_timeout_s: 2.0          # GameController packets come at 2 Hz: none for 2 s in a counted state, heartbeats only

rx:
  reorder_window: 64         # a sequence number up to 64 behind a teammate's newest is late, farther behind a restart

# The node (services/team_comm/node.hpp).
port: 0                          # 0: 10000 + team number (SPL rules); tests may set their own
listen_address: "0.0.0.0"        # the teammates' broadcast on every interface
broadcast_address: "255.255.255.255"  # the field network's broadcast (a robot overlay may name its subnet's)
tick_s: 0.05                     # the planner is asked 20 times a second
status_period_s: 1.0             # nao/team_messages at 1 Hz
clock_speedup: 1.0               # 1 on a robot; a GameController simulator's speed-up in tests
news:
  battery: 0.05                  # 5 % of charge
  temperature_c: 3.0             # hottest joint 3 C warmer or cooler
  obstacle_m: 0.3                # nearest obstacles moved 0.3 m, or one more or fewer
