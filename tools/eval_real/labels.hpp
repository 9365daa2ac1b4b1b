// The hand-made labels of hulks/unlabelled (tools/eval_real/labels/hulks_unlabelled.yaml): per
// image the field boundary polyline (or "none": no field), the robots (image extent, foot point,
// whether the feet are visible) and other things standing on the field (people, goal posts).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tools/eval_real/ground_truth.hpp"

namespace naostack::eval_real {

struct LabelledRobot {
  std::array<double, 4> box{};  // x_min, y_min, x_max, y_max (px, inclusive)
  double foot_x = 0, foot_row = 0;
  bool feet_visible = true;
};

struct LabelledImage {
  std::string image;      // file name in the set's folder
  bool has_field = true;  // false: "boundary: none"
  Polyline boundary;      // sorted by x
  std::vector<LabelledRobot> robots;
  std::vector<std::array<double, 4>> others;  // boxes of people, goal posts, ... standing on the field
};

struct LabelsFile {
  std::string set;  // e.g. "hulks/unlabelled"
  int width = 0, height = 0;
  double precision_px = 0;
  std::vector<LabelledImage> images;
};

// Parses a labels file. Throws std::runtime_error naming the file and the entry (image and
// member) that is missing, malformed or outside the image.
LabelsFile read_labels(const std::filesystem::path& path);

// Obstacle matching rule (README "Obstacles"): a detected foot point matches a robot with visible
// feet when its x lies within match_x_px of the robot's box and its row within match_row_px of
// the robot's foot row. Detections inside (match_x_px around) a robot box without visible feet
// or an "others" box are neutral; every other detection is a false obstacle.
struct MatchRules {
  double match_x_px = 12;
  double match_row_px = 15;
};

struct ObstacleScore {
  int robots_visible_feet = 0;
  int matched = 0;
  int false_obstacles = 0;
  int neutral = 0;
  std::vector<double> foot_row_errors;  // |detected - labelled| per matched robot
};

ObstacleScore score_obstacles(const LabelledImage& labels, const std::vector<std::array<double, 2>>& feet,
                              const MatchRules& rules = {});

}  // namespace naostack::eval_real
