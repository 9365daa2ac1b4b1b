// Visual obstacle detection after B-Human 2013 §2.2: obstacles are big non-green areas.
//
//   initial detection  a scan grid below the field boundary: rows 100 mm apart on the field
//                      (projected), columns a fixed distance apart; a grid point is a possible
//                      obstacle when more than k = 93 % of its cross-shaped neighbourhood (2n
//                      pixels vertically and horizontally, n = field line width there) is not
//                      green, counted from a one-dimensional sum image per grid row;
//   height check       scan up to the horizon or a continuous green patch and down to the foot
//                      point; lower than the minimum obstacle height at the foot -> discarded;
//   hand removal       from the lowest spot up, the area of that robot's hands is banned;
//   stitching          a lower-image obstacle cut by the image's top border and too short to pass
//                      is buffered in robot-relative field coordinates, moved by odometry, and its
//                      height check is continued in the next upper image;
//   clustering         remaining spots clustered by their foot points, centre of mass per cluster.
//
// Plain C++ (Eigen + the shared geometry and colour libraries), no DDS. One Detector per
// service: it owns every buffer, so process() allocates nothing once warmed up (§ hot paths).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "services/common/color/green_classifier.hpp"
#include "services/common/color/yuyv.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::visual_obstacles {

// The detector's parameters. Their keys, limits, units and meaning are params_table(), their
// values config/visual_obstacles.yaml (the paper's, §2.2, or DESIGN.md §6 "Vision" starting values).
struct Params {
  // Initial detection.
  double row_spacing_m;    // grid rows this far apart on the field
  int column_spacing_px;   // horizontal distance between grid points
  int min_row_spacing_px;  // far away, rows stay at least this far apart (n >= 1)
  double max_distance_m;   // no grid rows beyond this ground distance
  double non_green_share;  // k: more than this share of the cross is not green
  // The horizontal arm is at least this many field-line widths (measured along the row) long, so
  // a line pointing at the robot (wider in pixels than 2n beyond ~1 m) never fills it.
  double horizontal_arm_line_widths;
  double line_width_m;
  // Height check.
  double min_height_m;          // lower spots are discarded
  int green_patch_min_px;       // a "continuous patch of green" is at least this long...
  double green_patch_n_factor;  // ...and at least this many neighbourhood sizes n
  // Hand removal.
  double robot_height_m;    // top of the ban area above the lowest spot's foot
  double hand_reach_m;      // ban area extends this far left and right of the foot spot
  double hand_min_depth_m;  // banned spots' feet lie at least this much further away
  // A banned spot must be joined to the robot along its row; green gaps up to this wide (at the
  // spot's own foot distance) are bridged: a green jersey between arm and leg.
  double hand_bridge_m;
  // Clustering.
  double cluster_distance_m;  // spots whose foot points are this close are one obstacle
  int min_cluster_spots;
  double foot_depth_offset_m;  // added to the foot distance (front of the feet -> obstacle centre)
  // The foot point is the mean of the cluster's per-column lowest foot points that lie at most
  // this much further away than the nearest one (the near outline of the feet on the ground).
  double foot_outline_depth_m;
  // A robot stands on the carpet: beside its foot row, on at least one side, this share of a
  // window foot_side_m wide is green. A strip of floor above the carpet's edge has none.
  double foot_green_share;
  double foot_side_m;
  // Upper images: clusters whose spot columns span less than this at their foot are dropped.
  // A robot within about 3.7 m spans more than one grid column (8 px = 0.05 m there); a single
  // column closer by is the edge of a close robot whose feet are below the image, scanned down
  // to a gap between its legs.
  double min_width_m;
  // Upper images: a cluster reaching the image's first or last grid column is cut by the image's
  // side, and what is left of it in view must be at least this wide. A close robot with its body
  // beyond the side shows only an arm or the gap under its torso there, whose "foot" is not the
  // robot's; a robot whose feet are in view shows both legs.
  double border_min_width_m;
  // Stitching.
  double stitch_max_age_s;  // buffered lower-image obstacles older than this are dropped
  // A stitched candidate this close to one of the upper image's own obstacles takes it over (its
  // foot point is the lower image's); further candidates this close join it.
  double stitch_merge_distance_m;
  // Field boundary: without a valid boundary, scan up to the horizon (false) or skip the image.
  bool boundary_required;
  // A foot point must lie this many rows below the field boundary: spots on the background just
  // under it have their "foot" on the carpet's edge (robots do not stand there, §2.2).
  int boundary_foot_margin_px;
  // Use the field boundary in lower images too. The lower camera sees the ground 0.3-1.5 m away,
  // where the field's edge rarely is, and a close robot at the image's side pulls the boundary's
  // hull down to its feet there (no field beside it to pass over it).
  bool boundary_in_lower;
  // Image-space path (process_image_space): for images whose camera pose is unknown or doubtful
  // (a still image without a pose), where every metric rule above would be wrong by the pose's
  // error. Its scale comes from the image itself: the rows between an obstacle's foot and the field
  // boundary above it. A camera h above the ground sees the boundary below the horizon, and a
  // robot taller than h reaches up to the horizon, so a robot's image is at least as tall as
  // its foot lies below the boundary (its legs alone about 0.6 of it); things lying on the field
  // (lines, a ball) are a small share of it unless they lie at the field's far edge.
  int image_column_spacing_px;        // columns scanned this far apart
  int image_foot_green_px;            // a foot has at least this many green rows below it
  int image_bridge_min_px;            // the scan up bridges green gaps up to max(this, share x dist)
  double image_bridge_share;          // ...of the foot's rows below the boundary (dist)
  double image_min_height_share;      // non-green from the foot up: at least this x dist rows...
  double image_fill_share;            // ...or this share of those rows not green
  double image_min_width_share;       // the obstacle's columns at least this x dist wide...
  int image_min_width_px;             // ...and at least this many pixels
  double image_border_width_share;    // cut by the image's side: at least this x dist wide
  double image_max_width_share;       // at most this x dist wide (a line at the far edge is not)
  int image_edge_green_px;            // solid green below the boundary starts with this many green rows
  int image_edge_window_px;           // the edge's depth at a column: a quantile of the columns this far either side
  double image_edge_quantile;         // ...this one; feet lie boundary.foot_margin_px below that depth
  double image_join_share;            // neighbouring columns' feet within this x dist: one obstacle
  double image_notch_share;           // higher feet between them (the gap between the legs) up to this x dist wide
  double image_leg_gap_share;         // ...or up to this x the width of the obstacle's columns so far
  double image_hand_reach_share;      // hand removal: a higher obstacle this x dist beside a nearer one
  bool image_green_both_sides;        // field green beside the foot on both sides (inside the image), not one
  double image_foot_tolerance_share;  // columns whose foot lies this x dist above the lowest
                                      // one are the near outline of its feet (foot point)
};

// Keys, limits, units and meaning of Params (config/visual_obstacles.yaml, naostack-node --describe).
const runtime::ParamTable<Params>& params_table();

// Throws std::invalid_argument naming the key when a value is outside params_table()'s limits.
void validate(const Params& p);

// One row of the scan grid: image row y, neighbourhood half size n (vertical arm) and nh
// (horizontal arm) in pixels.
struct GridRow {
  int y = 0;
  int n = 1;
  int nh = 1;
  double distance_m = 0;  // ground distance of the row's points at the image centre column
};

// A grid point and its cross count, per arm (the centre pixel belongs to the horizontal arm).
struct GridPoint {
  int16_t x = 0, y = 0;
  int16_t h_non_green = 0, h_total = 0;
  int16_t v_non_green = 0, v_total = 0;
};

// A possible obstacle spot and what the filters made of it.
struct Spot {
  enum class State : uint8_t {
    kept,      // passed every filter
    too_low,   // height check failed
    no_foot,   // foot point not in this image or not on the ground
    hand,      // removed by hand removal
    buffered,  // lower image, cut by the top border, buffered for stitching
  };
  int x = 0, y = 0, n = 1;
  int top_y = 0, foot_y = 0;        // highest and lowest non-green row of the height scan
  bool top_at_border = false;       // the scan up reached the image's top row (not green, not horizon)
  int run_left = 0, run_right = 0;  // non-green run along the spot's row (short green gaps bridged)
  bool foot_at_border = false;      // the scan down reached the image's bottom row
  bool foot_valid = false;
  Eigen::Vector2d foot_field{0, 0};  // robot-relative, m
  double height_m = 0;
  State state = State::too_low;
  int cluster = -1;
};

struct Obstacle {
  Eigen::Vector2d foot_image{0, 0};    // pixels, in the image of `camera`
  Eigen::Vector2d foot_field{0, 0};    // robot-relative, m
  Eigen::Vector2d center_image{0, 0};  // centre of mass of the cluster's spots
  double width_m = 0;
  double height_m = 0;
  int camera = 0;         // 0 upper, 1 lower: the image the foot point is in
  bool stitched = false;  // height check completed in the upper image (§2.2 stitching)
  int spots = 0;
  // Found by process_image_space: foot_field, width_m and height_m are unknown (NaN), the
  // obstacle is known only in the image.
  bool image_only = false;
};

struct Stats {
  int grid_rows = 0;
  int grid_points = 0;
  long classified_pixels = 0;  // pixels classified for the neighbourhood counts (each at most once)
  int spots = 0;
  int too_low = 0;
  int no_foot = 0;
  int hands = 0;
  int off_field = 0;     // clusters without field green beside their foot
  int narrow = 0;        // upper image: clusters narrower than min_width_m (border_min_width_m when cut by the side)
  int wide = 0;          // image-space path: clusters wider than image_max_width_share allows
  int buffered = 0;      // lower image: stitch candidates buffered
  int stitch_tried = 0;  // upper image: buffered candidates projected into it
  int stitched = 0;      // upper image: stitched obstacles reported
};

struct Result {
  std::vector<GridRow> rows;
  std::vector<GridPoint> points;
  std::vector<Spot> spots;
  std::vector<Obstacle> obstacles;  // nearest first, at most max_obstacles
  Stats stats;
  int camera = 0;
};

// A lower-image obstacle waiting for the next upper image.
struct StitchCandidate {
  Eigen::Vector2d foot_robot{0, 0};  // robot-relative at the lower image's time
  Eigen::Vector2d foot_image{0, 0};  // in the lower image
  double visible_height_m = 0;       // where the lower image's top border cut it
  double width_m = 0;
  // The obstacle's sides as the lower image saw them, on the vertical plane through its foot
  // (robot-relative, left and right in the image): its spots' columns and those beside them
  // along their rows that failed the height check with their feet at its own.
  Eigen::Vector2d side_robot[2] = {{0, 0}, {0, 0}};
  bool sides_valid = false;
  geometry::Pose2 odometry;  // odometry pose at the lower image's time
  uint64_t stamp_ns = 0;
  int spots = 0;
};

// Rows of the scan grid from the bottom of the image up (§2.2: ground points 100 mm apart,
// projected; n is half the vertical distance to the next row). Clears and fills `out`.
void grid_rows(const geometry::CameraMatrix& cm, const Params& p, std::vector<GridRow>& out);

// Field boundary row per image column (pixel rows, continuous) from the hull points of
// nao/field_boundary (left to right), linearly interpolated and held flat beyond its ends.
// An empty hull gives -1 everywhere (no restriction).
void boundary_rows_from_hull(std::span<const Eigen::Vector2f> hull, int width, std::vector<float>& out);

class Detector {
public:
  static constexpr int max_obstacles = 32;  // nao::VisualObstacles bound

  explicit Detector(const Params& p, color::GreenClassifier green = color::GreenClassifier());

  // Processes one image. camera: 0 upper, 1 lower. boundary_rows: one row per column (points
  // at or above it are not scanned), or empty when no valid boundary is known. odometry: the
  // accumulated odometry pose at the image's time (moves buffered obstacles, §2.2 stitching).
  // The result stays valid until the next call.
  const Result& process(const color::YuyvView& img, const geometry::CameraMatrix& cm, int camera,
                        std::span<const float> boundary_rows, const geometry::Pose2& odometry, uint64_t stamp_ns);

  // The image-space path for an image without a trusted camera pose (Params::image_*): columns
  // image_column_spacing_px apart, from the bottom up, the lowest non-green run standing on
  // green (image_foot_green_px green rows below it, its foot boundary.foot_margin_px below the
  // boundary) that is tall for its place (image_min_height_share of its rows below the
  // boundary); neighbouring such columns overlapping in rows are one obstacle, kept when its
  // width fits that scale and, as in process(), field green lies beside its foot. Needs the
  // field boundary (boundary_rows, one per column): without it, no obstacles. Nothing is
  // stitched or buffered. Obstacles are image_only, nearest (lowest foot) first.
  const Result& process_image_space(const color::YuyvView& img, int camera, std::span<const float> boundary_rows);

  const Params& params() const { return p_; }
  const color::GreenClassifier& classifier() const { return green_; }
  void set_classifier(const color::GreenClassifier& g) { green_ = g; }
  std::span<const StitchCandidate> stitch_buffer() const { return {stitch_.data(), stitch_.size()}; }
  void clear_stitch_buffer()
  {
    stitch_.clear();
    lower_seen_.clear();
  }

private:
  void ensure_capacity(int width, int height);
  // Both paths' start of a frame: the image and boundary checked, the result emptied.
  void begin_frame(const color::YuyvView& img, int camera, std::span<const float> boundary);
  void initial_detection(const color::YuyvView& img, std::span<const float> boundary);
  void height_check(const color::YuyvView& img, const geometry::CameraMatrix& cm, int camera,
                    std::span<const float> boundary);
  void hand_removal(const color::YuyvView& img, const geometry::CameraMatrix& cm, int camera,
                    const geometry::Pose2& odometry, uint64_t stamp_ns);
  void row_runs(const color::YuyvView& img, const geometry::CameraMatrix& cm);
  void cluster(const color::YuyvView& img, const geometry::CameraMatrix& cm, int camera);
  struct FootEnd {
    int x = 0;         // first column beside the obstacle's foot outline (left end) / last of it (right end)
    double row = 0;    // the outline's row there
    double slope = 0;  // rows per column of the outline's end segment
  };
  bool green_beside_foot(const color::YuyvView& img, const FootEnd ends[2], int window, int band,
                         bool both = false) const;
  void buffer_stitch_candidates(const geometry::Pose2& odometry, uint64_t stamp_ns);
  void stitch(const color::YuyvView& img, const geometry::CameraMatrix& cm, double horizon,
              const geometry::Pose2& odometry, uint64_t stamp_ns);
  // Scan up from row y in column x; returns the top row; sets at_border.
  int scan_up(const color::YuyvView& img, int x, int y, int stop_row, int patch, bool& at_border) const;
  int scan_down(const color::YuyvView& img, int x, int y, int patch, bool& at_border) const;
  int green_patch(int n) const;
  bool add_obstacle(const Obstacle& o);
  // The steps of process_image_space() (image_space.cpp).
  void image_space_columns(const color::YuyvView& img, std::span<const float> boundary);
  void image_space_clusters(const color::YuyvView& img, std::span<const float> boundary);
  void image_space_hands(const color::YuyvView& img, std::span<const float> boundary);
  std::vector<int> img_foot_, img_top_;  // per scanned column: standing run (foot -1: none)
  struct ImageCluster {
    int x_first, x_last, top, foot, dist;
  };
  std::vector<ImageCluster> img_clusters_;  // beside r_.obstacles while process_image_space runs
  std::vector<int> img_cut_top_;            // per scanned column: top of the run cut by the bottom border (-1: none)
  std::vector<int> img_edge_, img_margin_, edge_buf_;  // per scanned column: the edge's depth, the feet's margin

  Params p_;
  color::GreenClassifier green_;
  Result r_;
  std::vector<int> prefix_;                         // one-dimensional sum image of the current grid row
  std::vector<uint8_t> in_arm_;                     // pixels of the current row inside some horizontal arm
  std::vector<int> col_top_, col_foot_, col_spot_;  // per grid column: last height scan interval
  std::vector<int> order_;                          // spot indices sorted (hand removal)
  std::vector<int> parent_;                         // union-find (clustering)
  std::vector<int> reps_, col_rep_;                 // clustering: one representative per column and foot row
  struct ClusterAcc {
    double sum_x = 0, sum_y = 0;
    int min_x = 0, max_x = 0, max_foot = -1, count = 0, kept = 0;
    double height = 0;
    Eigen::Vector2d outline{0, 0};  // mean of the near outline of its feet on the ground
    FootEnd ends[2];                // the outline's left and right ends in the image
    bool outline_valid = false;
    // Lower image, stitch candidates: the obstacle's sides (StitchCandidate::side_robot) and
    // their bearings from the camera's optical axis (left positive).
    Eigen::Vector2d side[2] = {{0, 0}, {0, 0}};
    double side_bearing[2] = {0, 0};
    bool sides_valid = false;
  };
  struct ContourPoint {
    int cluster, x, foot_y;
  };
  // The steps of cluster() (clustering.cpp).
  int cluster_root(int i);
  void join_spots();
  void accumulate_clusters(const geometry::CameraMatrix& cm);
  void add_stitch_sides(ClusterAcc& a, int i, const geometry::CameraMatrix& cm) const;
  void foot_outlines(const geometry::CameraMatrix& cm);
  size_t lower_hull(size_t k);
  void report_clusters(const color::YuyvView& img, const geometry::CameraMatrix& cm, int camera);
  std::vector<ClusterAcc> acc_;
  std::vector<ContourPoint> contour_, hull_;  // clustering: the columns' lowest feet, their lower hull
  std::vector<Eigen::Vector2d> outline_;
  std::vector<int> cluster_of_root_;
  std::vector<StitchCandidate> stitch_;
  std::vector<StitchCandidate> stitch_next_;
  std::vector<StitchCandidate> lower_seen_;  // the last lower image's obstacles (hand removal)
};

}  // namespace naostack::visual_obstacles
