# field_color (services/field_color, library services/common/color/field_color.hpp): the one
# field-colour model of all perception (issue 17), per camera, estimated from the images below the
# last field boundary (else below the horizon). One configuration for the sim and every real field.
step_px: 8                  # sample every 8th pixel of every 8th row of the region (4800 samples in a whole image)
min_samples: 200            # fewer samples in the region: no estimate
chroma_floor: 10            # chroma |(Cb-128, Cr-128)| below this is grey or white, never field
hue_min_deg: 150            # the broad green sector a carpet's hue may lie in (pure green 232,
hue_max_deg: 300            # yellow 171, cyan 289; red and blue jerseys lie outside)
hue_bin_deg: 4              # hue histogram bin width
bin_fraction: 0.05          # a bin joins the carpet's peak while it holds 5 % of the peak bin
hue_width_k: 3.0            # half width of the field's hue range: 3 robust sigmas of the peak...
hue_width_min_deg: 10       # ...at least 10 deg...
hue_width_max_deg: 30       # ...at most 30 deg
chroma_k: 0.45              # a pixel needs 45 % of the carpet's median chroma per luma (shadows scale both)
luma_margin: 10             # darkest field luma: the carpet's 1st percentile minus 10...
luma_min_of_ref: 0.25       # ...but at least a quarter of its median luma (deep shadow keeps ~1/3 of the light)
min_carpet_chroma: 15       # a carpet is clearly coloured: median chroma 15 (real carpets 18-70; tinted walls ~11)...
min_carpet_chroma_per_luma: 0.25  # ...or, dark, 0.25 chroma per luma (dark carpet 0.35; walls 0.1)
min_share: 0.3              # the carpet must cover 30 % of the region's samples, else the image has no field
good_share: 0.6             # 60 % carpet makes an estimate's quality 1
smoothing: 0.3              # weight of a new estimate in the model
confident: 0.5              # model confidence from which it replaces the configured green box
update_period_s: 0.1        # at most one estimate per camera per period (0.2 ms each)
boundary_max_age_s: 0.5     # the region is below the camera's last valid boundary when younger than this
boundary_window_s: 10       # share of images with a valid boundary over this window (health, monitor)
