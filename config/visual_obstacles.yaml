# visual_obstacles (services/visual_obstacles): obstacles as big non-green areas, paper §2.2.
# Values are the paper's or DESIGN.md §6 "Vision" starting values; the only place they are set.
# Keys, limits and units: services/visual_obstacles/params.cpp and node.cpp (naostack-node --describe).

grid:
  row_spacing_m: 0.1         # §2.2: grid rows are ground points exactly 100 mm apart, projected
  column_spacing_px: 8       # §2.2: fixed horizontal distance between grid points (80 columns at 640 px)
  min_row_spacing_px: 2      # far away rows stay this far apart (n >= 1 px)
  max_distance_m: 7.5        # no grid rows beyond this ground distance (field 9 m + border)

detection:
  non_green_share: 0.93      # §2.2: k = 93 % of the cross-shaped neighbourhood not green
  # The horizontal arm is at least this many field-line widths long (measured along the row):
  # beyond about twice the camera height a line pointing at the robot is wider than the paper's
  # 2n and would fill the cross; each arm must be more than k non-green.
  horizontal_arm_line_widths: 1.25
  line_width_m: 0.05         # SPL field line width (DESIGN.md §6)

height_check:
  min_height_m: 0.2          # DESIGN §6 min obstacle height: lower spots are discarded (§2.2)
  green_patch_min_px: 3      # a "continuous patch of green" ends the scan: at least this many px...
  green_patch_n_factor: 1.0  # ...and at least this many neighbourhood sizes n

hand_removal:
  robot_height_m: 0.6        # DESIGN §6 robot height: top of the ban area above the lowest spot
  hand_reach_m: 0.3          # §2.2 ban area: this far left and right of the lowest spot's foot
  hand_min_depth_m: 0.2      # banned spots' "feet" (hand undersides) lie at least this much further
  bridge_m: 0.15             # banned spots are joined to the robot along their row across green gaps up
                             # to this wide (a green jersey); a robot further away beside is not

clustering:
  cluster_distance_m: 0.25   # spots with foot points this close are one obstacle (§2.2 clustering)
  min_cluster_spots: 1       # clusters with fewer spots are dropped
  foot_depth_offset_m: 0.08  # lowest visible point (toes) -> obstacle position: half a NAO foot (0.16 m)
  foot_outline_depth_m: 0.1  # foot point: mean of the columns' foot points at most this far behind the nearest
                             # (the near outline of both feet, the gap between the legs bridged)
  min_width_m: 0.05          # (not in the paper) upper images: clusters narrower than this at their foot are
                             # dropped (a single grid column is the edge of a close robot cut off by the image)
  border_min_width_m: 0.12   # (issue 17) upper images: a cluster cut by the image's left or right side needs this width at
                             # its foot (both legs of a robot in view; an arm or the gap under a torso beyond the side is less)
  foot_green_share: 0.5      # (not in the paper) upper images: a robot stands on the carpet: beside its foot row, on
  foot_side_m: 0.1           # one side at least, half of a 0.1 m window is green; a strip of venue floor
                             # above the carpet's edge (a boundary detected too high) has none

stitching:
  max_age_s: 0.2             # §2.2 stitching: buffered lower-image obstacles older than this are dropped
  merge_distance_m: 0.3      # a stitched candidate this close to an upper-image obstacle takes it over (lower
                             # image's foot point); further candidates this close join it

boundary:
  required: false            # without a valid nao/field_boundary: scan up to the horizon (false) or skip
  wait_ms: 50                # wait this long for the image's field boundary before going without it
  foot_margin_px: 4          # foot points must lie this far below the boundary: spots on the background
                             # just above the carpet's edge have their "foot" on it (the paper accepts
                             # such false positives, §2.2; robots do not stand on the carpet's edge)
  in_lower: false            # lower camera (ground 0.3-1.5 m): the field's edge is rarely in view, and a
                             # close robot at the image's side pulls the boundary hull down to its feet

image_space:                 # (issue 17) images without a trusted camera pose (a still image): no metric rule,
                             # the scale is dist, the rows between a foot and the field boundary above it
                             # (visual_obstacles.hpp, Params::image_*). The camera h above the ground sees the
                             # boundary below the horizon; a robot (taller than h) reaches the horizon, its legs
                             # about 0.6 dist; lines and a ball lying on the field are a small share of dist
  column_spacing_px: 4       # columns scanned this far apart (160 at 640 px: far robots are 15-40 px wide)
  foot_green_px: 3           # a foot stands on green: at least this many green rows below it
  bridge_min_px: 2           # the scan up from a foot bridges green gaps up to this long (blurred edges)...
  bridge_share: 0.1         # ...or this share of dist (a green cast on a close robot's leg); a foot stands
                             # on more green than that
  min_height_share: 1.0      # non-green from the foot up at least dist rows (a robot is at least dist tall)...
  fill_share: 0.8            # ...or 80 % of those rows not green (a green cast, a jersey, the gap between the legs)
  min_width_share: 0.12      # an obstacle spans at least this share of dist (a leg side-on is about 0.16; a line
                             # pointing at the camera is about 0.1 of its rows below the horizon)...
  min_width_px: 8            # ...and at least 8 px (two columns)
  border_width_share: 0.3    # cut by the image's side: both legs in view (an arm beyond the side is less)
  max_width_share: 6.0       # at most 6 dist wide (robots side by side): a field line or a strip along the far edge,
                             # merged with the background, is wider
  edge_green_px: 4           # the edge's depth: from the boundary down to where 4 green rows in a row start (a
                             # blurred edge, a shadow or a dark strip along the carpet's edge is between)
  edge_window_px: 48         # a column's depth: the low quantile of the columns within 48 px either side (a robot
  edge_quantile: 0.25        # in front of the edge hides it in its own columns); feet lie foot_margin_px below it
  join_share: 0.25           # neighbouring columns with feet this close (one foot ahead of the other) are one obstacle
  notch_share: 0.5           # higher feet between them, or no feet, up to half of dist wide: the gap between the legs...
  leg_gap_share: 1.25        # ...or up to 1.25 the obstacle's width so far (one leg; the gap is about as wide as a leg;
                             # where the boundary is above the image, dist is only a lower bound)
  hand_reach_share: 0.6      # hand removal (§2.2, in the image): a higher obstacle joined to a nearer one along its foot rows
                             # within 0.6 of the nearer one's dist beside it is its arm (hand_reach_m 0.3 m / 0.5 m camera height)
  green_both_sides: true     # field green beside the foot on both sides (in the image): a robot stands on the carpet;
                             # a dark or blurred strip along the far edge goes on beside itself (one side: 3 false
                             # obstacles more on the real images, ten times the false ones on the sim)
  foot_tolerance_share: 0.1  # foot point: mean column of the feet within a tenth of dist of the lowest

green:                       # the shared YCbCr green classifier (services/common/color)
  y_min: 40
  y_max: 220
  cb_min: 0
  cb_max: 118
  cr_min: 0
  cr_max: 118
