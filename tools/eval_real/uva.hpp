// The UvA set (../shared/realimages/uva): each image's camera matrix from the robot's recorded
// head and torso angles, the SPL field (DESIGN.md §6) projected into it from a place on the
// field, and the place fitted to the image's white line pixels. No DDS.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "services/common/geometry/geometry.hpp"
#include "tools/perceive/pose.hpp"

namespace naostack::eval_real {

// One row of a `<place>_record.csv`: head angles (measured, "...sens") and torso angles.
// Throws std::runtime_error naming the file and the missing column or bad value.
perceive::CameraPose read_uva_record(const std::filesystem::path& csv);

struct UvaPlace {
  double x_m = 0, y_m = 0, heading_deg = 0;  // as positions.json gives them (motion-capture frame)
};
// positions.json: place name -> place. Throws naming the file and the entry.
std::map<std::string, UvaPlace> read_uva_positions(const std::filesystem::path& json);

// SPL field (DESIGN.md §6): line segments (centre circle as a polygon) and the carpet's edge
// (the field plus its 0.7 m border), field frame, metres.
struct FieldModel {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> lines;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> carpet_edge;
  static FieldModel spl();
};

// White line pixels of a BGR image below the horizon (brighter than their surroundings and
// unsaturated), as a distance transform: each pixel's distance in px to the nearest line pixel.
cv::Mat line_distance(const cv::Mat& bgr, const geometry::CameraMatrix& cm);

// Mean distance (truncated at truncate_px) of the field lines projected from `place` (robot in
// the field frame) to the image's line pixels, over samples on the ground within max_range_m;
// samples counts them. A place that sees too few samples scores truncate_px.
double line_residual(const FieldModel& f, const geometry::CameraMatrix& cm, const geometry::Pose2& place,
                     const cv::Mat& distance, double truncate_px, int* samples = nullptr, double max_range_m = 6.0);

// The robot's place fitted to the line pixels by a local search (coarse grid, then shrinking
// steps) around `start` within radius_m and heading_rad.
struct PlaceFit {
  geometry::Pose2 place;
  double residual_px = 0;
  int samples = 0;
};
PlaceFit fit_place(const FieldModel& f, const geometry::CameraMatrix& cm, const cv::Mat& distance,
                   const geometry::Pose2& start, double radius_m, double heading_rad, double truncate_px);

// Row per image column where the projected carpet edge (the last ground point of the carpet
// along the column, nearest the horizon) lies; -1 where the column sees no carpet. Columns whose
// carpet reaches above the image top get row 0.
std::vector<float> carpet_edge_rows(const geometry::CameraMatrix& cm, const geometry::Pose2& place, int width,
                                    int height, double half_length_m, double half_width_m);

}  // namespace naostack::eval_real
