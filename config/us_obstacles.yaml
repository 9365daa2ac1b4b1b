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
# Not in the paper: one obstacle's cells can fall apart into neighbouring clusters (part of its
# arc freed by the other cone, a dropout); clusters with centres nearer than this are reported as
# one obstacle (a NAO is about 0.3 m across). 0: never merged.
merge_distance_m: 0.3
min_cluster_cells: 4         # §2.1 reports every cluster; smaller ones are arc fragments (narrowing) and specks
# Not in the paper: a single cone's echo lies somewhere on a 90 deg arc. Its arc marks only the
# cells within this many occupied entries of the arc's best-supported cell, so arcs from other
# cones and robot positions intersect down to the obstacle instead of leaving the cone's width
# marked (false obstacles beside it). -1: every cell of the arc (§2.1 as written).
arc_narrowing_slack: 4
centre_depth_m: 0.125        # not in the paper: reported centre this far behind the heard front (0.05 = plain weighted mean)

# §2.1 assumes an upright torso (the model is 2-D): above this tilt from vertical (LoLA torso
# angles; a fall, getting up) no measurement is entered. A walk tilts the torso a few degrees.
max_tilt_rad: 0.26           # 15 deg (estimate: well above walking, below falling)

# Floor echoes (§2.1: "larger measurements sometimes result from the floor"): the cones' lower
# edge meets the floor at a slant distance that shrinks as the torso pitches forward (or rolls to
# a side). Echoes from (expected floor - margin) on are entered as "free up to there".
floor:
  sonar_height_m: 0.377      # torso in the walking stand (0.317 m) + transducers 0.06 m above it
  depression_deg: 17.0       # upright, the floor echoes from 17 deg below horizontal: ~1.29 m (estimate, as config/sim.yaml)
  margin_m: 0.1              # 2 sigma of the floor echo's spread (config/sim.yaml: 0.05 m); nearer ones are obstacles

# Own arms held in front (goalkeeper, carrying, arm motions) echo at a hand's length; while one is
# in front, nearer echoes are not entered (neither free nor occupied: what is behind is hidden).
arms:
  max_shoulder_pitch_rad: 0.8  # hanging: ~1.5 rad, on the thighs sitting (hal_nao): 0.9, held in front: ~0-0.7 (the cones hear them below ~0.75)
  max_shoulder_roll_rad: 0.8   # held out sideways is not in front
  echo_within_m: 0.35          # the arm is within ~0.3 m of the transducers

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
# Cleared while penalized (§2.1): the penalty in game/state of the robot's own player number
# (its identity, nao/identity; no number: game/state is not applied).
