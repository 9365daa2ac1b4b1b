// Per-robot extrinsic camera calibration (issue 17): fits geometry::ExtrinsicCalibration (each
// camera's roll, pitch, yaw correction, optionally the body's roll and pitch) to images of the
// field taken at a known place. No DDS; naostack-calibrate (calibrate_main.cpp) wraps it.
//
// Per image (a Shot: the image, its camera, the joint and torso angles, the robot's place):
//  1. What is seen. The field colour is estimated on the image (color::FieldColorEstimator,
//     config/field_color.yaml) and the field boundary detected with it (field_boundary library,
//     config/field_boundary.yaml): the boundary hull, sampled every 4 columns, is the seen field
//     border. Line pixels: runs of bright, uncoloured pixels (luma above the carpet's by
//     line_luma_margin, not field colour) with field colour on both sides, no wider than
//     line_width_factor times the width a 5 cm line has there and no narrower than
//     line_min_width_factor times it; their centres, from row and column scans, are the seen
//     line points when the next row (column) has one within 2 px too (a line continues).
//  2. What should be seen. The field lines and the carpet's edge (eval_real::FieldModel, the SPL
//     field of DESIGN.md §6) are sampled on the ground (5 mm steps, kept every sample_spacing_px
//     in the image) and projected through the camera matrix of the shot's pose with the current
//     calibration (geometry::camera_matrix: the robot's one camera-matrix function).
//  3. The fit. Each projected sample is matched to the nearest seen point of its kind within a
//     gate (starting at gate_start_px, shrinking to gate_end_px); its residual is the distance
//     along the projected line's image normal (point to line). Levenberg-Marquardt with a Cauchy
//     loss (scale loss_px) over the free corrections, a weak prior (prior_sigma_deg) towards zero
//     so that corrections the images cannot tell apart stay at zero, matching again after every
//     step. Jacobians by central differences.
// The reported residual is the mean distance from every projected line sample in view to the
// nearest seen line point, truncated at truncate_px: comparable before and after the fit.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "services/common/color/field_color.hpp"
#include "services/common/color/yuyv.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "tools/eval_real/uva.hpp"

namespace naostack::calibrate {

// One image of the field taken at a known place.
struct Shot {
  std::string name;  // for messages (the image file)
  geometry::CameraId camera = geometry::CameraId::Upper;
  color::YuyvView image;
  geometry::JointAngles joints{};  // HeadYaw/HeadPitch and the legs (the torso height)
  double torso_angle_x_rad = 0, torso_angle_y_rad = 0;
  geometry::Pose2 place;  // the robot on the field (field frame, DESIGN.md §6)
};

struct Options {
  bool fit_body = false;         // also fit body roll and pitch (needs several head yaws or both cameras)
  double gate_start_px = 40;     // first matching radius (a 3 deg error moves lines about 30 px)
  double gate_end_px = 6;        // last matching radius
  double loss_px = 2.0;          // Cauchy loss scale
  double truncate_px = 10;       // the reported residual's truncation
  double prior_sigma_deg = 3.0;  // weak prior towards zero per correction
  double border_weight = 0.5;    // weight of a border sample against a line sample
  double sample_spacing_px = 4;  // projected samples at least this far apart in the image
  double max_range_m = 6.0;      // line samples farther than this are not used (too thin to see)
  int max_iterations = 60;
  double line_luma_margin = 30;        // a line pixel is this much brighter than the carpet's median luma
  double line_width_factor = 2.5;      // a run may be this many times the expected line width (+3 px)
  double line_min_width_factor = 0.5;  // ... and must be at least this many times it
  int min_line_points = 60;            // fewer seen line points in a shot: an error (no lines found)
  int min_matched = 40;                // fewer matched samples over all shots after the fit: an error
  double max_residual_px = 5.0;        // a larger residual after the fit: an error (wrong place or pose)
};

// The detectors' settings, from config/field_color.yaml and config/field_boundary.yaml.
struct Detectors {
  color::FieldColorParams field_color;
  field_boundary::Params boundary;
  color::GreenBox green;  // the boundary detector's start box (replaced by the estimated colour)
  static Detectors load(const std::filesystem::path& config_dir);
};

// What one shot shows.
struct Seen {
  std::vector<Eigen::Vector2d> line_points;
  std::vector<Eigen::Vector2d> border_points;
  color::FieldColor field_color;
};
// Throws std::runtime_error naming the shot when the image shows no field colour or too few line
// points, or the image size does not match the camera (640x480 or 1280x960 with nao_v6 intrinsics).
Seen see(const Shot& shot, const Detectors& d, const Options& o, const geometry::CameraMatrix& nominal);

struct ShotResult {
  std::string name;
  double residual_before_px = 0, residual_after_px = 0;
  int samples = 0;  // projected line samples in view (after the fit)
  int matched = 0;  // samples matched within the last gate (lines and border)
  int line_points = 0, border_points = 0;
  Seen seen;  // what the image showed (for overlays)
};

struct Result {
  geometry::ExtrinsicCalibration calibration;
  double residual_before_px = 0, residual_after_px = 0;  // over all shots' line samples
  double median_after_px = 0;                            // median point-to-line distance of the matched
  int matched = 0;
  int iterations = 0;
  std::vector<std::string> fitted;  // names of the fitted corrections ("upper.pitch", ..., "body_roll")
  std::vector<double> sigma_deg;    // their standard deviations from the fit (same order)
  std::vector<ShotResult> shots;
};

// Fits the corrections starting at `start` (usually zero, or the robot's current calibration).
// Throws std::runtime_error naming what is wrong (no shots, a shot without lines, too few matches).
Result fit(const std::vector<Shot>& shots, const eval_real::FieldModel& field, const Detectors& d, const Options& o,
           const geometry::ExtrinsicCalibration& start = {});

// The camera matrix of a shot with a calibration (the intrinsics of the shot's image size).
geometry::CameraMatrix shot_camera_matrix(const Shot& s, const geometry::ExtrinsicCalibration& c);

// Mean truncated distance (px) of the field lines projected with `c` to the seen line points,
// and the number of samples in view (the figure Result reports).
double line_residual(const Shot& s, const Seen& seen, const eval_real::FieldModel& field,
                     const geometry::ExtrinsicCalibration& c, const Options& o, int* samples = nullptr);

}  // namespace naostack::calibrate
