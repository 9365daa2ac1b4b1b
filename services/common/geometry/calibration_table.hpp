// The per-robot extrinsic calibration (geometry::ExtrinsicCalibration) as declared parameters:
// keys, limits, units and meaning, read from a node's config under a prefix (the camera node:
// `calibration.` of config/camera.yaml, set per robot by config/robots/<robot>/camera.yaml).
// The file is in degrees; the struct in radians.
#pragma once

#include <filesystem>
#include <string>

#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::geometry {

// Largest correction the table accepts: a camera more than this off its nominal mounting is a
// broken head, not a calibration (B-Human's corrections are a few degrees at most).
inline constexpr double kMaxCameraCorrectionDeg = 10.0;
inline constexpr double kMaxBodyCorrectionDeg = 10.0;

// Keys upper.roll_deg, upper.pitch_deg, upper.yaw_deg, lower.*, body_roll_deg, body_pitch_deg.
const runtime::ParamTable<ExtrinsicCalibration>& calibration_table();

// The calibration of <config_dir>/camera.yaml with the overlay <overlay_dir>/camera.yaml when that
// exists (empty overlay_dir: none): what the camera node of that robot uses. Throws
// runtime::ParamError naming the file and the key.
ExtrinsicCalibration read_calibration(const std::filesystem::path& config_dir,
                                      const std::filesystem::path& overlay_dir = {});

// The calibration as the YAML text of a camera.yaml overlay (the `calibration:` block, degrees).
std::string calibration_yaml(const ExtrinsicCalibration& c);

}  // namespace naostack::geometry
