// Ground truth of naostack-eval-real: the field boundary per image column from a per-pixel class
// mask (HULKs labelled set) or from a hand-made polyline (labels file), and the error of a
// detected boundary row against it. The rule is written down in tools/eval_real/README.md
// ("Ground truth"); the constants below are its numbers. No DDS, no OpenCV.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace naostack::eval_real {

// HULKs mask classes (RGB colours in ../shared/realimages/README.md).
enum class MaskClass : uint8_t { Field, Line, Ball, Goal, Robot, Other, Uncertain };
// Class of an RGB mask colour; nullopt for a colour that is not one of the seven.
std::optional<MaskClass> mask_class(uint8_t r, uint8_t g, uint8_t b);

struct Mask {
  int width = 0;
  int height = 0;
  std::vector<MaskClass> cls;  // row-major, width * height
  MaskClass at(int x, int y) const { return cls[static_cast<size_t>(y) * width + x]; }
};

struct TruthRules {
  // A column whose own field top lies more than this below the upper hull of the field is
  // occluded (something stands on the field there: robot, goal, person, box): the hull bridges it.
  int occluded_gap_px = 12;
  // Uncertain pixels directly above a column's field top widen its tolerance band by at most this.
  int max_uncertain_px = 16;
  // Fewer field pixels connected to the bottom row than this share of the image: "no field".
  double min_field_share = 0.005;
};

// Field boundary ground truth of one image, per column.
struct BoundaryTruth {
  int width = 0;
  int height = 0;
  bool has_field = false;       // some column has a boundary
  std::vector<float> row;       // boundary row per column; < 0: no field in this column
  std::vector<float> band_top;  // a detection in [band_top, band_bottom] is error 0
  std::vector<float> band_bottom;
  std::vector<uint8_t> bridged;  // 1: column occluded, row interpolated by the hull
  bool known(int x) const { return x >= 0 && x < width && row[static_cast<size_t>(x)] >= 0; }
  // Distance of a detected row to the tolerance band at column x (0 inside); column must be known().
  double error(int x, double detected_row) const;
};

// The mask rule (README "Ground truth, hulks/labelled").
BoundaryTruth boundary_from_mask(const Mask& m, const TruthRules& rules = {});

// A hand-made polyline of (x, row) points, sorted by x: linear between them, no field outside
// their x range, band = the row (labels carry their precision in the file's header).
struct Polyline {
  std::vector<std::pair<double, double>> points;
};
BoundaryTruth boundary_from_polyline(const Polyline& p, int width, int height);

// Upper convex hull (image rows grow downwards: the hull lies on or above every point) of
// points sorted by x, evaluated at every integer column from the first point's x to the last's.
std::vector<float> upper_hull_rows(const std::vector<std::pair<int, int>>& points_sorted_by_x);

}  // namespace naostack::eval_real
