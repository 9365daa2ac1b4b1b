// Reads visual_obstacles::Params from config/visual_obstacles.yaml (every key; a missing or
// wrongly typed key is a ParamError naming the file and key). Templated on the params type so
// the library stays free of the DDS runtime; the node and naostack-eval-obstacles share it.
#pragma once

#include <string>

#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles {

template <class ParamsT> Params read_params(const ParamsT& c)
{
  Params p;
  p.row_spacing_m = c.template get<double>("grid.row_spacing_m");
  p.column_spacing_px = c.template get<int>("grid.column_spacing_px");
  p.min_row_spacing_px = c.template get<int>("grid.min_row_spacing_px");
  p.max_distance_m = c.template get<double>("grid.max_distance_m");
  p.non_green_share = c.template get<double>("detection.non_green_share");
  p.horizontal_arm_line_widths = c.template get<double>("detection.horizontal_arm_line_widths");
  p.line_width_m = c.template get<double>("detection.line_width_m");
  p.min_height_m = c.template get<double>("height_check.min_height_m");
  p.green_patch_min_px = c.template get<int>("height_check.green_patch_min_px");
  p.green_patch_n_factor = c.template get<double>("height_check.green_patch_n_factor");
  p.robot_height_m = c.template get<double>("hand_removal.robot_height_m");
  p.hand_reach_m = c.template get<double>("hand_removal.hand_reach_m");
  p.hand_min_depth_m = c.template get<double>("hand_removal.hand_min_depth_m");
  p.hand_bridge_m = c.template get<double>("hand_removal.bridge_m");
  p.cluster_distance_m = c.template get<double>("clustering.cluster_distance_m");
  p.min_cluster_spots = c.template get<int>("clustering.min_cluster_spots");
  p.foot_depth_offset_m = c.template get<double>("clustering.foot_depth_offset_m");
  p.foot_green_share = c.template get<double>("clustering.foot_green_share");
  p.foot_side_m = c.template get<double>("clustering.foot_side_m");
  p.foot_outline_depth_m = c.template get<double>("clustering.foot_outline_depth_m");
  p.min_width_m = c.template get<double>("clustering.min_width_m");
  p.stitch_max_age_s = c.template get<double>("stitching.max_age_s");
  p.stitch_merge_distance_m = c.template get<double>("stitching.merge_distance_m");
  p.boundary_required = c.template get<bool>("boundary.required");
  p.boundary_foot_margin_px = c.template get<int>("boundary.foot_margin_px");
  p.boundary_in_lower = c.template get<bool>("boundary.in_lower");
  return p;
}

}  // namespace naostack::visual_obstacles
