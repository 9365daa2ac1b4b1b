// The detector's parameters, declared once: key, limits, unit and meaning of every member of
// Params. Their values are config/visual_obstacles.yaml's.
#include <stdexcept>
#include <string>

#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles {

const runtime::ParamTable<Params>& params_table()
{
  using runtime::above;
  using runtime::any_number;
  using runtime::at_least;
  using runtime::between;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<Params>()
          .number("grid.row_spacing_m", &Params::row_spacing_m, above(0), "m",
                  "grid rows are ground points this far apart, projected (§2.2: 100 mm)")
          .number("grid.column_spacing_px", &Params::column_spacing_px, at_least(1), "px",
                  "fixed horizontal distance between grid points (§2.2)")
          .number("grid.min_row_spacing_px", &Params::min_row_spacing_px, at_least(2), "px",
                  "far away, grid rows stay at least this far apart (n >= 1 px)")
          .number("grid.max_distance_m", &Params::max_distance_m, above(0), "m",
                  "no grid rows beyond this ground distance")
          .number("detection.non_green_share", &Params::non_green_share, between(0, 1), "",
                  "k: a grid point is a spot when more than this share of its cross is not green (§2.2: 0.93)")
          .number("detection.horizontal_arm_line_widths", &Params::horizontal_arm_line_widths, at_least(0),
                  "line widths", "the cross's horizontal arm is at least this many field-line widths long")
          .number("detection.line_width_m", &Params::line_width_m, above(0), "m", "SPL field line width")
          .number("height_check.min_height_m", &Params::min_height_m, above(0), "m",
                  "spots lower than this at their foot are discarded (§2.2 height check)")
          .number("height_check.green_patch_min_px", &Params::green_patch_min_px, at_least(1), "px",
                  "a continuous patch of green that ends the scan is at least this long (§2.2)...")
          .number("height_check.green_patch_n_factor", &Params::green_patch_n_factor, at_least(0), "n",
                  "...and at least this many neighbourhood sizes n")
          .number("hand_removal.robot_height_m", &Params::robot_height_m, above(0), "m",
                  "top of the ban area above the lowest spot's foot (§2.2 hand removal)")
          .number("hand_removal.hand_reach_m", &Params::hand_reach_m, at_least(0), "m",
                  "the ban area extends this far left and right of the lowest spot's foot (§2.2)")
          .number("hand_removal.hand_min_depth_m", &Params::hand_min_depth_m, at_least(0), "m",
                  "banned spots' feet (hand undersides) lie at least this much further away")
          .number("hand_removal.bridge_m", &Params::hand_bridge_m, at_least(0), "m",
                  "banned spots join the robot along their row across green gaps up to this wide (a jersey)")
          .number("clustering.cluster_distance_m", &Params::cluster_distance_m, above(0), "m",
                  "spots whose foot points are this close are one obstacle (§2.2 clustering)")
          .number("clustering.min_cluster_spots", &Params::min_cluster_spots, at_least(1), "spots",
                  "clusters with fewer spots are dropped")
          .number("clustering.foot_depth_offset_m", &Params::foot_depth_offset_m, any_number(), "m",
                  "added to the foot distance: lowest visible point (toes) -> obstacle position")
          .number("clustering.foot_outline_depth_m", &Params::foot_outline_depth_m, at_least(0), "m",
                  "foot point: mean of the columns' foot points at most this far behind the nearest")
          .number("clustering.min_width_m", &Params::min_width_m, at_least(0), "m",
                  "upper images: clusters narrower than this at their foot are dropped (not in the paper)")
          .number("clustering.border_min_width_m", &Params::border_min_width_m, at_least(0), "m",
                  "upper images: clusters cut by the image's left or right side need this width at their foot")
          .number("clustering.foot_green_share", &Params::foot_green_share, in(0, 1), "",
                  "upper images: this share of a window beside the foot row is green on one side at least")
          .number("clustering.foot_side_m", &Params::foot_side_m, above(0), "m",
                  "width of that window beside the foot row")
          .number("stitching.max_age_s", &Params::stitch_max_age_s, at_least(0), "s",
                  "buffered lower-image obstacles older than this are dropped (§2.2 stitching)")
          .number("stitching.merge_distance_m", &Params::stitch_merge_distance_m, at_least(0), "m",
                  "a stitched candidate this close to an upper-image obstacle takes it over")
          .flag("boundary.required", &Params::boundary_required,
                "without a valid field boundary: skip the image (true) or scan up to the horizon (false)")
          .number("boundary.foot_margin_px", &Params::boundary_foot_margin_px, at_least(0), "px",
                  "foot points must lie this many rows below the field boundary")
          .flag("boundary.in_lower", &Params::boundary_in_lower, "use the field boundary in lower images too")
          .number("image_space.column_spacing_px", &Params::image_column_spacing_px, at_least(1), "px",
                  "no camera pose (image-space path): columns scanned this far apart")
          .number("image_space.foot_green_px", &Params::image_foot_green_px, at_least(1), "px",
                  "a foot has at least this many green rows below it")
          .number("image_space.bridge_min_px", &Params::image_bridge_min_px, at_least(0), "px",
                  "the scan up from a foot bridges green gaps up to this long...")
          .number("image_space.bridge_share", &Params::image_bridge_share, at_least(0), "dist",
                  "...or this share of the foot's rows below the field boundary (dist), if longer")
          .number("image_space.min_height_share", &Params::image_min_height_share, above(0), "dist",
                  "non-green from the foot up at least this share of dist (a robot's legs: about 0.6)")
          .number("image_space.fill_share", &Params::image_fill_share, between(0, 1), "",
                  "...or this share of those rows above the foot not green (gaps in a robot)")
          .number("image_space.min_width_share", &Params::image_min_width_share, at_least(0), "dist",
                  "an obstacle's columns span at least this share of dist...")
          .number("image_space.min_width_px", &Params::image_min_width_px, at_least(1), "px",
                  "...and at least this many pixels")
          .number("image_space.border_width_share", &Params::image_border_width_share, at_least(0), "dist",
                  "an obstacle cut by the image's left or right side spans at least this share of dist")
          .number("image_space.max_width_share", &Params::image_max_width_share, above(0), "dist",
                  "an obstacle spans at most this share of dist (a line at the far edge is wider)")
          .number("image_space.edge_green_px", &Params::image_edge_green_px, at_least(1), "px",
                  "solid green below the boundary starts with this many green rows (the edge's depth)")
          .number("image_space.edge_window_px", &Params::image_edge_window_px, at_least(0), "px",
                  "a column's edge depth is a quantile of the depths of the columns this far either side...")
          .number("image_space.edge_quantile", &Params::image_edge_quantile, between(0, 1), "",
                  "...this quantile; feet lie boundary.foot_margin_px below it")
          .number("image_space.join_share", &Params::image_join_share, at_least(0), "dist",
                  "neighbouring columns whose feet lie within this share of dist of the lowest are one obstacle")
          .number("image_space.notch_share", &Params::image_notch_share, at_least(0), "dist",
                  "columns with higher feet between them (the gap between the legs) join up to this share of dist wide")
          .number("image_space.leg_gap_share", &Params::image_leg_gap_share, at_least(0), "",
                  "...or up to this share of the obstacle's width so far (the gap between the legs)")
          .number("image_space.hand_reach_share", &Params::image_hand_reach_share, at_least(0), "dist",
                  "hand removal: a higher obstacle joined to a nearer one within this share of its dist beside it")
          .flag("image_space.green_both_sides", &Params::image_green_both_sides,
                "field green beside an obstacle's foot on both sides inside the image (false: on one side)")
          .number("image_space.foot_tolerance_share", &Params::image_foot_tolerance_share, at_least(0), "dist",
                  "foot point: mean column of the feet at most this share of dist above the lowest");
  return t;
}

void validate(const Params& p)
{
  if (const std::string what = params_table().check(p); !what.empty()) {
    throw std::invalid_argument("visual_obstacles parameter " + what);
  }
}

}  // namespace naostack::visual_obstacles
