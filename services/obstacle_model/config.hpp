// Reads obstacle_model::Params from config/obstacle_model.yaml (every key; a missing or wrongly
// typed key is a ParamError naming the file and key). Templated so the library needs no runtime.
#pragma once

#include "services/obstacle_model/obstacle_model.hpp"

namespace naostack::obstacle_model {

template <class ParamsT> Params read_params(const ParamsT& c)
{
  Params p;
  p.association_distance_m = c.template get<double>("tracking.association_distance_m");
  p.merge_distance_m = c.template get<double>("tracking.merge_distance_m");
  p.forget_after_s = c.template get<double>("tracking.forget_after_s");
  p.max_position_sigma_m = c.template get<double>("tracking.max_position_sigma_m");
  p.accel_noise_mps2 = c.template get<double>("tracking.accel_noise_mps2");
  p.initial_velocity_sigma_mps = c.template get<double>("tracking.initial_velocity_sigma_mps");
  p.velocity_min_updates = c.template get<int>("velocity.min_updates");
  p.velocity_min_span_s = c.template get<double>("velocity.min_span_s");
  p.velocity_max_sigma_mps = c.template get<double>("velocity.max_sigma_mps");
  p.vision_distance_sigma_ratio = c.template get<double>("vision.distance_sigma_ratio");
  p.vision_min_sigma_m = c.template get<double>("vision.min_sigma_m");
  p.vision_bearing_sigma_rad = c.template get<double>("vision.bearing_sigma_rad");
  p.sonar_min_sigma_m = c.template get<double>("sonar.min_sigma_m");
  p.bumper_threshold = c.template get<double>("bumper.threshold");
  p.bumper_min_frames = c.template get<int>("bumper.min_frames");
  p.bumper_x_m = c.template get<double>("bumper.x_m");
  p.bumper_y_m = c.template get<double>("bumper.y_m");
  p.bumper_sigma_m = c.template get<double>("bumper.sigma_m");
  p.arm_delay_s = c.template get<double>("arm.delay_s");
  p.arm_window_frames = c.template get<int>("arm.window_frames");
  p.arm_error_threshold_rad = c.template get<double>("arm.error_threshold_rad");
  p.arm_min_stiffness = c.template get<double>("arm.min_stiffness");
  p.arm_command_timeout_s = c.template get<double>("arm.command_timeout_s");
  p.arm_x_m = c.template get<double>("arm.x_m");
  p.arm_y_m = c.template get<double>("arm.y_m");
  p.arm_sigma_m = c.template get<double>("arm.sigma_m");
  return p;
}

}  // namespace naostack::obstacle_model
