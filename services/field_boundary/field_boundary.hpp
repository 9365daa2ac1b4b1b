// Field boundary detection (paper §3, "Detecting the Field Boundary"). Plain C++ on Eigen and
// the shared green classifier; no DDS (node.hpp wraps it).
//
// Per image:
//  1. Vertical scanlines every scan_spacing_px, from the bottom of the image upwards, only below
//     the horizon. Each green pixel adds green_reward to the scanline's score, each non-green
//     pixel subtracts non_green_penalty, or far_non_green_penalty when the pixel projects farther
//     than far_distance_m (3.5 m): the gap to a neighbouring field, seen from afar, is small in
//     the image next to that field's green, so it must cost more (§3). The pixel where the score
//     is highest is the scanline's boundary spot.
//  2. The upper convex hull of the spots, computed again and again (up to max_hull_iterations),
//     each time removing the hull point with the largest vertical distance to its neighbours
//     (outliers in the upward direction, Reinhardt §3.5.4 as cited in §3).
//  3. Each hull is scored by the spots near it (hull_above_px above ... hull_below_px below); the
//     best hull is the field boundary.
//  4. Lower-camera boundaries are carried into the next upper image through odometry
//     (LowerCameraMemory): the upper scanlines start at the carried boundary, as B-Human 2013 did.
//     A scanline whose score never pays off keeps the carried row as its spot only with field
//     under it in this image (at a close robot the carried row falls on the robot's body).
// The naive "first green of sufficient size from the top" detector the paper replaced is here
// too (detect_naive), for the evaluation and the benchmark baseline.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "services/common/color/field_color.hpp"
#include "services/common/color/green_classifier.hpp"
#include "services/common/color/yuyv.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::field_boundary {

// The detector's parameters; their keys, limits, units and meaning are params_table(), their
// values config/field_boundary.yaml (the paper's and B-Human 2013's: reward 1, penalty 1, penalty
// 2 beyond 3.5 m, hull band 2 px above / 5 px below, 20 iterations).
struct Params {
  int scan_spacing_px;        // horizontal distance of the scanlines
  int green_reward;           // score per green pixel
  int non_green_penalty;      // score lost per non-green pixel up to far_distance_m
  int far_non_green_penalty;  // ... and beyond it
  double far_distance_m;      // higher penalty for pixels projecting beyond this
  int horizon_margin_px;      // scan stops this many rows below the horizon
  int max_hull_iterations;    // hulls computed, each without the previous worst point
  int hull_above_px;          // a spot this far above a hull counts as near it
  int hull_below_px;          // ... and this far below
  int min_spots;              // fewer spots (after dropping empty edge columns): invalid
  int lower_min_green_below;  // green pixels needed in the 1.5x run under a lower-camera spot or a kept carried one
  bool use_lower_camera;      // carry lower-camera boundaries into the upper image
  double carry_max_age_s;     // a carried lower-camera boundary older than this is dropped
  int naive_min_green_run;    // baseline: first vertical run of this many green pixels
  double min_field_share;     // less green than this below the best hull (all scanlines): no field, invalid
  // Spots on a blurred edge (issue 17, see solid_green_index).
  int spot_solid_green_px;
  int spot_solid_max_px;
  // Hull ends (issue 17, see straighten_ends): an end segment bending more than end_max_bend (px
  // per px) away from the hull's course over the end_baseline_px before it, and measured by fewer
  // than end_min_support of the spots under it, is an occluder at the image's side, not the edge.
  double end_max_bend;
  double end_min_support;
  int end_baseline_px;
  int end_max_span_px;
};

// Keys (top level of config/field_boundary.yaml), limits, units and meaning of Params; the
// green box is color::green_box_table() under "green.".
const runtime::ParamTable<Params>& params_table();

// Throws std::invalid_argument naming the key when a value is outside params_table()'s limits.
void validate(const Params& p);

using Point = Eigen::Vector2f;  // image: x column, y row (pixel indices); field: x, y metres

struct Boundary {
  bool valid = false;
  geometry::CameraId camera = geometry::CameraId::Upper;
  std::vector<Point> spots;         // image, one per scanline that found field
  std::vector<Point> hull;          // image, left to right: the field boundary
  std::vector<Point> hull_field_m;  // the hull points projected to the ground, robot-relative
  int hulls_computed = 0;
  int best_hull = -1;         // index among the computed hulls
  int best_hull_score = 0;    // spots near the best hull
  int carried_points = 0;     // lower-camera points used to start the upper scanlines
  int straightened_ends = 0;  // hull ends replaced by the hull's course (straighten_ends)
  double field_share = 0;     // green share of the scanned pixels below the best hull (no field: low)

  // Boundary row at column x: linear between hull points, extended along the first/last
  // segment beyond the ends. height (no field) when invalid.
  double row_at(double x, int height) const;
};

// The scanline score of §3 on one column of classified pixels, bottom-up. Exposed for tests.
//   green[i]: pixel at row start_row - i is green; i in [0, n).
//   far_row: rows above it (row < far_row) project beyond far_distance_m.
//   initial_score: score at start_row (negative when the scan starts below the image, see
//   LowerCameraMemory).
// Returns the row of the highest score (ties: the upper row), or start_row + 1 ("no field",
// i.e. the spot stays below the scanned part) when no prefix scores above initial_score.
struct ColumnScore {
  int spot_row;
  int score;
};
ColumnScore score_column(const uint8_t* green, int n, int start_row, int far_row, int initial_score, const Params& p);

// Step 1b (not in the paper; issue 17): the score's best row is the top of the scanline's last
// green stretch that pays off, and on a blurred or mixed edge (motion blur, a dark background
// with a tint of the carpet's hue) its top rows are a mix of green and non-green: the spot lands
// up to 8 px above where the carpet starts. The spot moves down to the first row from which
// spot_solid_green_px pixels in a row are green, at most spot_solid_max_px; without one the spot
// stays. On a sharp edge that is the spot itself. green[i] is the spot's pixel (score_column's
// array, bottom-up), the result the new index (<= i).
int solid_green_index(const uint8_t* green, int i, const Params& p);

// Upper convex hull (image y down: the hull lies on or above every point) of points sorted by
// x, Andrew's monotone chain. Points with equal x: the upper one is kept.
void upper_hull(const std::vector<Point>& sorted, std::vector<Point>& hull);
// Index of the hull point with the largest vertical distance to its neighbours (end points:
// the one neighbour) — the point the next iteration removes (§3).
int worst_hull_point(const std::vector<Point>& hull);
// Row of a polyline (left to right) at column x, extended beyond the ends along the end segments.
double polyline_row(const std::vector<Point>& hull, double x);
// The same, but held at the end rows beyond the ends (nothing was measured there); hull not empty.
double hull_row(const std::vector<Point>& hull, double x);
// Spots within above_px above or below_px below the hull (on it counts too).
int hull_score(const std::vector<Point>& hull, const std::vector<Point>& spots, int above_px, int below_px);

// Step 4 (not in the paper; issue 17): the upper hull must end at the outermost spots, and where a
// robot or a person stands at the image's side those are its feet, far below the edge hidden behind
// it: the hull's end segment then drops steeply to them (a robot at the right border pulls the
// boundary 100-250 px down there). Inside the image the hull bridges such occluders; at the ends
// nothing lies beyond to bridge to. From the innermost hull point within end_max_span_px of the
// outermost spot: where the hull bends there by more than end_max_bend px per px away from its
// course before (the slope over end_baseline_px) and what follows is not measured (at most 2
// spots in those columns, or fewer than end_min_support of them within the hull band), the hull
// points after it are replaced by the course carried on to the end column. A true bend of the
// edge at the image's side (a field corner) has its spots along the hull and stays.
// Returns how many ends were straightened (0..2).
int straighten_ends(std::vector<Point>& hull, const std::vector<Point>& spots, const Params& p);

// Step 5 (not in the paper; issue 17): an image without field (a hall, a ceiling, people) still has
// stray green pixels and so spots. The best hull is only a boundary when at least min_field_share
// of the pixels below it (to the image's bottom, over all scanlines) are green; otherwise no field.

// Steps 2 and 3 on a list of spots sorted by x: hulls[0..computed) are the successive upper
// hulls (each without the previous hull's worst point), best the index of the one with the most
// spots near it (ties: the earlier), score its count. work and hulls are caller-owned buffers
// (hulls needs max_hull_iterations entries), so the detector reuses them without allocating.
struct HullChoice {
  int computed = 0;
  int best = -1;
  int score = 0;
};
HullChoice choose_hull(const std::vector<Point>& spots, const Params& p, std::vector<Point>& work,
                       std::vector<std::vector<Point>>& hulls);

// Remembers the last lower-camera boundary in robot-relative field coordinates with the
// odometry pose at which it was seen; returns it moved into the robot frame of a later pose.
class LowerCameraMemory {
public:
  void remember(const std::vector<Point>& hull_field_m, const geometry::Pose2& odometry, uint64_t stamp_ns);
  void clear() { points_.clear(); }
  // Points in the robot frame at `odometry`; empty when nothing is remembered or it is older
  // than max_age_s at stamp_ns.
  const std::vector<Point>& carried(const geometry::Pose2& odometry, uint64_t stamp_ns, double max_age_s);

private:
  std::vector<Point> points_;
  std::vector<Point> moved_;
  geometry::Pose2 pose_;
  uint64_t stamp_ns_ = 0;
};

class FieldBoundaryDetector {
public:
  // `green`: the classifier of config/field_boundary.yaml's green box (or a calibrated one).
  FieldBoundaryDetector(const Params& p, const color::GreenClassifier& green);

  // Detects the boundary in one image. carried: lower-camera boundary points in the robot frame
  // now (from LowerCameraMemory), used for upper images only; may be null. The result is owned
  // by the detector and valid until the next call; no allocation after the first few calls.
  const Boundary& detect(const color::YuyvView& img, const geometry::CameraMatrix& cm, geometry::CameraId camera,
                         const std::vector<Point>* carried = nullptr);

  // The naive approach the paper replaced (§3: "scan the image downwards to find the first
  // green of sufficient size"), on the same scanlines, from the horizon down; spots only,
  // the hull is the spots themselves.
  const Boundary& detect_naive(const color::YuyvView& img, const geometry::CameraMatrix& cm, geometry::CameraId camera);

  void set_classifier(const color::GreenClassifier& g) { green_ = g; }
  const color::GreenClassifier& classifier() const { return green_; }
  const Params& params() const { return p_; }

  // Per-column scan limits of the last detect(): first scanned row (bottom), last (top), far row.
  struct ScanLine {
    int x;
    int start_row;
    int end_row;
    int far_row;
    int initial_score;
  };
  const std::vector<ScanLine>& scanlines() const { return lines_; }

private:
  void start_result(geometry::CameraId camera);  // out_ empty and invalid, for this camera
  void plan_scanlines(const color::YuyvView& img, const geometry::CameraMatrix& cm, geometry::CameraId camera,
                      const std::vector<Point>* carried);
  void fit_hull(const color::YuyvView& img, const geometry::CameraMatrix& cm);
  // Enough green in the 1.5 x lower_min_green_below rows from `row` down for a spot there (the
  // whole count, or with full_count false the same share of the rows left in the image).
  bool field_under(const color::YuyvView& img, int x, int row, bool full_count) const;

  Params p_;
  color::GreenClassifier green_;
  Boundary out_;
  std::vector<ScanLine> lines_;
  std::vector<uint8_t> column_;
  std::vector<Point> carried_img_;
  std::vector<Point> work_;
  std::vector<std::vector<Point>> hulls_;
};

// The regions the field-colour model is estimated from (issue 17), as the first row of column x
// that belongs to them: below the horizon (`height`, none of the column, where the column has no
// horizon), or below a boundary hull with 3 rows of margin (the edge itself is mixed). The
// field_color node's tracker, the offline detection below, naostack-perceive and the benchmark
// all take their regions from here.
int first_row_below_horizon(const geometry::CameraMatrix& cm, int x, int height);
int first_row_below_hull(const std::vector<Point>& hull, int x);

// One image without history (offline tools: naostack-perceive, naostack-eval-real): what the
// field_color and field_boundary nodes converge to on a still image. The field-colour model is
// estimated below the horizon, the boundary detected with it, the model estimated again below that
// boundary and the boundary detected again. No field in the image (the estimate finds none): the
// boundary is invalid and `why` says why. The detector keeps the classifier used last.
struct ModelledBoundary {
  color::FieldColor field_color;  // the last estimate (field false: none)
  std::string why;                // why there is no field colour, when there is none
  Boundary boundary;
};
ModelledBoundary detect_with_field_color(FieldBoundaryDetector& detector, color::FieldColorEstimator& estimator,
                                         const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                         geometry::CameraId camera);

}  // namespace naostack::field_boundary
