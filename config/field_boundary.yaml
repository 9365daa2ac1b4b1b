# field_boundary (paper §3). Defaults: the paper's and B-Human 2013's values (DESIGN.md §6 "Vision").
scan_spacing_px: 8          # horizontal distance of the bottom-up scanlines (<= 160 scanlines per image)
green_reward: 1             # §3: reward per green pixel
non_green_penalty: 1        # §3: penalty per non-green pixel
far_non_green_penalty: 2    # §3: higher penalty for non-green pixels projecting beyond far_distance_m
far_distance_m: 3.5         # §3: 3.5 m
horizon_margin_px: 0        # scanlines end this many rows below the horizon (§3: below the horizon only)
max_hull_iterations: 20     # §3 / Reinhardt 3.5.4: hulls computed, each without the previous worst point
hull_above_px: 2            # best hull: spots within 2 px above ...
hull_below_px: 5            # ... or 5 px below count as near it
min_spots: 3                # fewer boundary spots: the boundary is invalid
lower_min_green_below: 5    # a lower-camera spot, or an upper one kept at a carried boundary, needs this many green pixels in the 7 below it (B-Human 2013)
use_lower_camera: true      # carry lower-camera boundaries into the next upper image through odometry (§3)
carry_max_age_s: 0.1        # a carried lower-camera boundary older than this is dropped (3 frames at 30 Hz)
naive_min_green_run: 5      # baseline only (eval, perceive --naive): first run of this many green pixels from the top
min_field_share: 0.1        # (issue 17) less green than 10 % among the scanned pixels below the best hull: no field, no boundary
spot_solid_green_px: 4      # (issue 17) a spot moves down to the first row starting 4 green pixels in a row (a blurred edge)...
spot_solid_max_px: 8        # ...at most 8 px
end_max_bend: 0.3           # (issue 17) a hull end segment bending more than 0.3 px/px from the hull's course before it...
end_min_support: 0.5        # ...with fewer than half of the spots in its columns near it (or at most 2) is an occluder at the
end_baseline_px: 160        # image's side: replaced by the hull's course over the 160 columns before the end...
end_max_span_px: 200        # ...from a hull point at most 200 px in from the outermost spot (a close robot's width)
green:                      # start value of the green classifier (services/common/color), inclusive bounds, until the
                            # camera's field-colour model (nao/field_color) is confident
  y_min: 40
  y_max: 220
  cb_min: 0
  cb_max: 118
  cr_min: 0
  cr_max: 118
