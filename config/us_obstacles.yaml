# us_obstacles node (services/us_obstacles): the ultrasound obstacle grid of B-Human 2013, paper
# §2.1, with the paper's and B-Human 2013's values (DESIGN.md §6).

grid:
  cells: 80                  # §2.1: 80 x 80 cells ...
  size_m: 2.7                # ... about 2.7 m x 2.7 m (33.75 mm cells), robot always in the centre
history: 16                  # §2.1: each cell is a ring buffer of its last 16 measurements
occupied_threshold: 10       # §2.1: part of an obstacle when at least 10 of the 16 say occupied
max_distance_m: 1.2          # §2.1: distances capped at 1.2 m (longer ones sometimes come from the floor)
min_distance_m: 0.27         # at or below: a "close" measurement that only strengthens existing obstacles (B-Human 2013)
arc_thickness_m: 0.1         # §2.1: an arc 100 mm thick is marked occupied at the measured distance
forget_period_s: 2.0         # §2.1: an empty measurement is added to every cell every two seconds
further_echoes_occupied: false  # §2.1: further echoes only free the area up to themselves (B-Human 2013)
min_cluster_cells: 1         # §2.1 reports every cluster; raise to drop single-cell specks
centre_depth_m: 0.125        # not in the paper: reported centre this far behind the heard front (0.05 = plain weighted mean)

# §2.1 measuring cones, one per transmitter/receiver pair: origin between transmitter and
# receiver (robot frame, m), axis angle and opening (deg). B-Human 2013 values (DESIGN.md §6).
# LoLA on a NAO V6 measures left_to_left (Sonar[0]) and right_to_right (Sonar[1]) only.
cones:
  left_to_left:
    x_m: 0.0507
    y_m: 0.03785
    angle_deg: 22.5
    opening_deg: 90.0
  right_to_right:
    x_m: 0.0507
    y_m: -0.03785
    angle_deg: -22.5
    opening_deg: 90.0
  left_to_right:
    x_m: 0.0507
    y_m: -0.00375
    angle_deg: -2.5
    opening_deg: 90.0
  right_to_left:
    x_m: 0.0507
    y_m: 0.00375
    angle_deg: 2.5
    opening_deg: 90.0

sonar:
  # LoLA sends a frame every 12 ms but the sonar measures at about 10 Hz and repeats its last
  # value in between; entering every frame would weigh one echo eight times. One measurement is
  # entered every 8th nao/sensors frame (96 ms), and nao/us_obstacles is published then.
  frames_per_measurement: 8

# Grid snapshot in nao/us_obstacles (occupied count per cell) for the monitor, at a low rate;
# 0 disables it. Needs grid.cells^2 <= 6400 (the IDL bound).
snapshot_period_ms: 500

# Cleared while penalized (§2.1): the penalty of this player in game/state. Set per robot by the
# overlay; team_number 0 ignores game/state.
game:
  team_number: 0
  player_number: 0
