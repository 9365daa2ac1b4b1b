#include "services/visual_obstacles/visual_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "services/visual_obstacles/detector_geometry.hpp"

namespace naostack::visual_obstacles {

namespace {

using detail::camera_ground;
using detail::first_ground_row;
using detail::height_at_foot;
using geometry::CameraMatrix;

}  // namespace

void grid_rows(const CameraMatrix& cm, const Params& p, std::vector<GridRow>& out)
{
  out.clear();
  const int h = cm.intrinsics.height;
  const double cx = cm.intrinsics.center_px_x;
  const int ground_top = first_ground_row(cm);
  if (ground_top >= h) return;
  const auto g0 = geometry::image_to_field(cm, {cx, h - 0.5});
  if (!g0) return;
  Eigen::Vector2d dir = *g0 - camera_ground(cm);
  if (dir.norm() < 1e-9) {
    const Eigen::Vector3d ax = cm.camera_to_ground.linear().col(0);
    dir = Eigen::Vector2d(ax.x(), ax.y());
  }
  if (dir.norm() < 1e-9) return;
  dir.normalize();

  // §2.2: the vertical distance between grid rows comes from projecting ground points exactly
  // row_spacing_m apart; far away, where that is under min_row_spacing_px, rows keep that spacing.
  bool fixed_spacing = false;
  for (int k = 0;; ++k) {
    int y;
    if (out.empty()) {
      y = h - 1;
    } else if (!fixed_spacing) {
      const Eigen::Vector2d g = *g0 + dir * (k * p.row_spacing_m);
      const auto px = geometry::field_to_image(cm, g);
      if (!px) break;
      y = static_cast<int>(std::floor(px->y()));
      if (out.back().y - y < p.min_row_spacing_px) {
        fixed_spacing = true;
        y = out.back().y - p.min_row_spacing_px;
      }
    } else {
      y = out.back().y - p.min_row_spacing_px;
    }
    if (y < ground_top || y < 0) break;
    const auto f = geometry::image_to_field(cm, {cx, y + 0.5});
    if (!f) break;
    const double dist = f->norm();
    if (dist > p.max_distance_m) break;
    out.push_back({y, 1, 1, dist});
  }
  // n: half the vertical distance to the neighbouring (next further) row (§2.2), i.e. the field
  // line's width there measured vertically. The horizontal arm also covers the line's width
  // measured along the row (larger than n beyond about twice the camera height).
  for (size_t i = 0; i < out.size(); ++i) {
    const int s = i + 1 < out.size() ? out[i].y - out[i + 1].y : (i > 0 ? out[i - 1].y - out[i].y : 2);
    out[i].n = std::max(1, s / 2);
    const double wh = geometry::line_width_px(cm, out[i].y + 0.5, p.line_width_m);
    const int need = static_cast<int>(std::ceil((p.horizontal_arm_line_widths * wh - 1.0) / 2.0));
    out[i].nh = std::max(out[i].n, need);
  }
}

void boundary_rows_from_hull(std::span<const Eigen::Vector2f> hull, int width, std::vector<float>& out)
{
  out.assign(static_cast<size_t>(std::max(0, width)), -1.0f);
  if (hull.empty() || width <= 0) return;
  size_t j = 0;
  for (int x = 0; x < width; ++x) {
    const float u = x + 0.5f;
    while (j + 1 < hull.size() && hull[j + 1].x() < u) ++j;
    float row;
    if (u <= hull.front().x()) {
      row = hull.front().y();
    } else if (j + 1 >= hull.size()) {
      row = hull.back().y();
    } else {
      const auto& a = hull[j];
      const auto& b = hull[j + 1];
      const float dx = b.x() - a.x();
      row = dx > 1e-6f ? a.y() + (b.y() - a.y()) * (u - a.x()) / dx : std::min(a.y(), b.y());
    }
    out[static_cast<size_t>(x)] = row;
  }
}

Detector::Detector(const Params& p, color::GreenClassifier green) : p_(p), green_(std::move(green))
{
  validate(p_);
  ensure_capacity(640, 480);
}

void Detector::ensure_capacity(int width, int height)
{
  const size_t cols = static_cast<size_t>(width / p_.column_spacing_px + 1);
  const size_t rows = static_cast<size_t>(height / p_.min_row_spacing_px + 2);
  if (prefix_.size() < static_cast<size_t>(width) + 1) prefix_.resize(static_cast<size_t>(width) + 1);
  if (col_top_.size() < cols) {
    col_top_.resize(cols);
    col_foot_.resize(cols);
    col_spot_.resize(cols);
    col_rep_.resize(cols);
  }
  const size_t points = cols * rows;
  if (r_.rows.capacity() < rows) r_.rows.reserve(rows);
  if (r_.points.capacity() < points) r_.points.reserve(points);
  if (r_.spots.capacity() < points) {
    r_.spots.reserve(points);
    order_.reserve(points);
    parent_.reserve(points);
    reps_.reserve(points);
    contour_.reserve(points);
    hull_.reserve(cols);
    outline_.reserve(cols);
    acc_.reserve(points);
    cluster_of_root_.reserve(points);
  }
  r_.obstacles.reserve(max_obstacles);
  stitch_.reserve(max_obstacles);
  stitch_next_.reserve(max_obstacles);
  lower_seen_.reserve(2 * max_obstacles);
}

int Detector::green_patch(int n) const
{
  return std::max(p_.green_patch_min_px, static_cast<int>(std::lround(p_.green_patch_n_factor * n)));
}

void Detector::begin_frame(const color::YuyvView& img, int camera, std::span<const float> boundary)
{
  if (!img.valid()) throw std::invalid_argument("visual_obstacles: invalid image view");
  if (!boundary.empty() && boundary.size() != static_cast<size_t>(img.width))
    throw std::invalid_argument("visual_obstacles: boundary has " + std::to_string(boundary.size()) +
                                " columns, image has " + std::to_string(img.width));
  ensure_capacity(img.width, img.height);
  r_.rows.clear();
  r_.points.clear();
  r_.spots.clear();
  r_.obstacles.clear();
  r_.stats = {};
  r_.camera = camera;
}

const Result& Detector::process(const color::YuyvView& img, const CameraMatrix& cm, int camera,
                                std::span<const float> boundary, const geometry::Pose2& odometry, uint64_t stamp_ns)
{
  if (!img.valid()) throw std::invalid_argument("visual_obstacles: invalid image view");
  if (cm.intrinsics.width != img.width || cm.intrinsics.height != img.height)
    throw std::invalid_argument("visual_obstacles: camera matrix is for " + std::to_string(cm.intrinsics.width) + "x" +
                                std::to_string(cm.intrinsics.height) + ", image is " + std::to_string(img.width) + "x" +
                                std::to_string(img.height));
  begin_frame(img, camera, boundary);
  const bool upper = camera == 0;
  if (!cm.valid) {
    if (!upper) {
      stitch_.clear();
      lower_seen_.clear();
    }
    return r_;
  }
  const auto hz = geometry::horizon_row(cm);
  const double horizon = hz ? *hz : -1.0;
  if (!upper && !p_.boundary_in_lower) boundary = {};

  if (!boundary.empty() || !p_.boundary_required || (!upper && !p_.boundary_in_lower)) {
    grid_rows(cm, p_, r_.rows);
    initial_detection(img, boundary);
    height_check(img, cm, camera, boundary);
    hand_removal(img, cm, camera, odometry, stamp_ns);
    stitch_next_.clear();
    cluster(img, cm, camera);
  }
  if (upper) {
    stitch(img, cm, horizon, odometry, stamp_ns);
  } else {
    buffer_stitch_candidates(odometry, stamp_ns);
  }
  std::sort(r_.obstacles.begin(), r_.obstacles.end(), [](const Obstacle& a, const Obstacle& b) {
    return a.foot_field.squaredNorm() < b.foot_field.squaredNorm();
  });
  return r_;
}

// §2.2 initial detection: per grid row a one-dimensional sum image of "not green" over the
// horizontal arms (each pixel of the row classified once, however much the arms overlap), plus
// the vertical arms, which tile the column between neighbouring rows.
void Detector::initial_detection(const color::YuyvView& img, std::span<const float> boundary)
{
  const int w = img.width, h = img.height;
  const int step = p_.column_spacing_px;
  const int x0 = step / 2;
  int prev_top = h;  // the lower row's vertical arms reach up to here; ours stop below it
  for (const GridRow& row : r_.rows) {
    const int y = row.y, n = row.n, nh = row.nh;
    int filled = 0;  // prefix_[0..filled] valid
    prefix_[0] = 0;
    for (int x = x0; x < w; x += step) {
      if (!boundary.empty() && !(static_cast<float>(y) + 0.5f > boundary[static_cast<size_t>(x)])) continue;
      const int lo = std::max(0, x - nh), hi = std::min(w - 1, x + nh);
      const uint8_t* line = img.row(y);
      while (filled <= hi) {
        int v = 0;
        if (filled >= lo) {
          const uint8_t* m = line + (filled & ~1) * 2;
          v = green_.is_green(m[(filled & 1) * 2], m[1], m[3]) ? 0 : 1;
          ++r_.stats.classified_pixels;
        }
        prefix_[static_cast<size_t>(filled) + 1] = prefix_[static_cast<size_t>(filled)] + v;
        ++filled;
      }
      const int h_non_green = prefix_[static_cast<size_t>(hi) + 1] - prefix_[static_cast<size_t>(lo)];
      const int h_total = hi - lo + 1;
      int v_non_green = 0;
      const int up_end = std::max(0, y - n);
      const int down_end = std::min({h - 1, y + n, prev_top - 1});
      for (int r = y - 1; r >= up_end; --r) v_non_green += green_.is_green(img, x, r) ? 0 : 1;
      for (int r = y + 1; r <= down_end; ++r) v_non_green += green_.is_green(img, x, r) ? 0 : 1;
      const int v_total = (y - up_end) + std::max(0, down_end - y);
      r_.stats.classified_pixels += v_total;
      r_.points.push_back({static_cast<int16_t>(x), static_cast<int16_t>(y), static_cast<int16_t>(h_non_green),
                           static_cast<int16_t>(h_total), static_cast<int16_t>(v_non_green),
                           static_cast<int16_t>(v_total)});
      // More than k of the cross not green; required of each arm, so that a field line of any
      // orientation (which fills one arm) is no spot.
      if (h_non_green > p_.non_green_share * h_total && (v_total == 0 || v_non_green > p_.non_green_share * v_total)) {
        Spot s;
        s.x = x;
        s.y = y;
        s.n = n;
        r_.spots.push_back(s);
      }
    }
    prev_top = y - n;
  }
  r_.stats.grid_rows = static_cast<int>(r_.rows.size());
  r_.stats.grid_points = static_cast<int>(r_.points.size());
  r_.stats.spots = static_cast<int>(r_.spots.size());
}

int Detector::scan_up(const color::YuyvView& img, int x, int y, int stop_row, int patch, bool& at_border) const
{
  // Up to the horizon or a continuous patch of green (§2.2 height check).
  at_border = false;
  int top = y, run = 0;
  for (int r = y - 1; r >= stop_row; --r) {
    if (green_.is_green(img, x, r)) {
      if (++run >= patch) return top;
    } else {
      run = 0;
      top = r;
    }
  }
  if (stop_row <= 0) {
    at_border = true;  // the image ends before the obstacle does (lower camera: stitching)
    return top;
  }
  return stop_row;  // reached the horizon: at least as tall as the camera is high
}

int Detector::scan_down(const color::YuyvView& img, int x, int y, int patch, bool& at_border) const
{
  int foot = y, run = 0;
  for (int r = y + 1; r < img.height; ++r) {
    if (green_.is_green(img, x, r)) {
      if (++run >= patch) break;
    } else {
      run = 0;
      foot = r;
    }
  }
  // Cut by the bottom border only if the obstacle reaches it: green all the way from the foot to
  // the border ends it as well as a full patch does (close to the border, the rows left are
  // fewer than a patch of the spot's n).
  at_border = run < std::min(patch, p_.green_patch_min_px);
  return foot;
}

void Detector::height_check(const color::YuyvView& img, const CameraMatrix& cm, int camera,
                            std::span<const float> boundary)
{
  const int stop = first_ground_row(cm);
  const int step = p_.column_spacing_px;
  std::fill(col_top_.begin(), col_top_.end(), -1);
  std::fill(col_foot_.begin(), col_foot_.end(), -1);
  for (size_t i = 0; i < r_.spots.size(); ++i) {
    Spot& s = r_.spots[i];
    const size_t col = static_cast<size_t>(s.x / step);
    if (col_top_[col] >= 0 && s.y >= col_top_[col] && s.y <= col_foot_[col]) {
      // Same non-green run as a lower spot of this column: same scan result.
      const Spot& o = r_.spots[static_cast<size_t>(col_spot_[col])];
      s.top_y = o.top_y;
      s.foot_y = o.foot_y;
      s.top_at_border = o.top_at_border;
      s.foot_at_border = o.foot_at_border;
    } else {
      const int patch = green_patch(s.n);
      s.top_y = scan_up(img, s.x, s.y, stop, patch, s.top_at_border);
      s.foot_y = scan_down(img, s.x, s.y, patch, s.foot_at_border);
      col_top_[col] = s.top_y;
      col_foot_[col] = s.foot_y;
      col_spot_[col] = static_cast<int>(i);
    }
    const auto foot = geometry::image_to_field(cm, {s.x + 0.5, s.foot_y + 1.0});
    s.foot_valid = foot.has_value();
    if (s.foot_valid) s.foot_field = *foot;
    const bool off_field =
        !boundary.empty() && s.foot_y + 1.0f < boundary[static_cast<size_t>(s.x)] + p_.boundary_foot_margin_px;
    if (!s.foot_valid || s.foot_at_border || off_field) {
      s.state = Spot::State::no_foot;
      ++r_.stats.no_foot;
      continue;
    }
    s.height_m = height_at_foot(cm, {s.x + 0.5, static_cast<double>(s.top_y)}, s.foot_field);
    if (s.height_m >= p_.min_height_m) {
      s.state = Spot::State::kept;
    } else if (camera == 1 && s.top_at_border) {
      s.state = Spot::State::buffered;
    } else {
      s.state = Spot::State::too_low;
      ++r_.stats.too_low;
    }
  }
}

// §2.2 hand removal: the lowest spot (in image coordinates) is assumed to be a robot's foot;
// from it up, the area that should hold that robot's hands is banned. Spots in it whose foot
// lies clearly further away (a hand's lower edge projected to the ground) are removed.
// The non-green run along each candidate spot's row, bridging green gaps shorter than a green
// patch; spots of one row inside one run share it (each pixel of a run is looked at once).
void Detector::row_runs(const color::YuyvView& img, const CameraMatrix& cm)
{
  const Eigen::Vector2d c = camera_ground(cm);
  int row = -1, left = 0, right = -1, foot = -1;
  for (Spot& s : r_.spots) {
    if (s.state != Spot::State::kept && s.state != Spot::State::buffered) continue;
    if (s.y != row || s.x > right || s.foot_y != foot) {
      const double d = std::max(0.1, (s.foot_field - c).norm());
      const int bridge = static_cast<int>(p_.hand_bridge_m * cm.intrinsics.focal_px_x / d);
      const int patch = std::max(green_patch(s.n), bridge + 1);
      const uint8_t* line = img.row(s.y);
      auto green = [&](int x) {
        const uint8_t* m = line + (x & ~1) * 2;
        return green_.is_green(m[(x & 1) * 2], m[1], m[3]);
      };
      int run = 0;
      left = s.x;
      for (int x = s.x - 1; x >= 0; --x) {
        if (!green(x)) {
          run = 0;
          left = x;
        } else if (++run >= patch) {
          break;
        }
      }
      run = 0;
      right = s.x;
      for (int x = s.x + 1; x < img.width; ++x) {
        if (!green(x)) {
          run = 0;
          right = x;
        } else if (++run >= patch) {
          break;
        }
      }
      // Joined to whatever lies within a bridge of the run's ends, too.
      left -= bridge;
      right += bridge;
      row = s.y;
      foot = s.foot_y;
    }
    s.run_left = left;
    s.run_right = right;
  }
}

void Detector::hand_removal(const color::YuyvView& img, const CameraMatrix& cm, int camera,
                            const geometry::Pose2& odometry, uint64_t stamp_ns)
{
  row_runs(img, cm);
  const Eigen::Vector2d c = camera_ground(cm);
  // Bans the hand area of a robot whose foot is at `foot` (robot-relative), seen at image column
  // x_ref, half as wide as half_width_m: spots t inside it whose own foot lies clearly further
  // away and whose row joins them to that robot (x_ref inside their non-green run).
  auto ban = [&](const Eigen::Vector2d& foot, double half_width_m, double x_ref, int below_row, size_t from) {
    const Eigen::Vector2d v = foot - c;
    const double dist = v.norm();
    if (dist < 1e-6) return;
    const Eigen::Vector2d lateral = Eigen::Vector2d(-v.y(), v.x()) / dist * (p_.hand_reach_m + half_width_m);
    const auto pl = geometry::field_to_image(cm, Eigen::Vector2d(foot + lateral));
    const auto pr = geometry::field_to_image(cm, Eigen::Vector2d(foot - lateral));
    const auto pt = geometry::field_to_image(cm, Eigen::Vector3d(foot.x(), foot.y(), p_.robot_height_m));
    if (!pl || !pr) return;
    const double x_lo = std::min(pl->x(), pr->x()), x_hi = std::max(pl->x(), pr->x());
    const double top_row = pt ? pt->y() : -1e9;
    for (size_t b = from; b < order_.size(); ++b) {
      Spot& t = r_.spots[static_cast<size_t>(order_[b])];
      if (t.state == Spot::State::hand || t.state == Spot::State::no_foot || t.foot_y >= below_row) continue;
      // A hand (or the torso between the legs) is joined to its robot's body along its row; a
      // robot further away beside this one is separated from it by green.
      if (x_ref < t.run_left || x_ref > t.run_right + 1) continue;
      const double u = t.x + 0.5;
      if (u < x_lo || u > x_hi || t.foot_y + 1.0 < top_row) continue;
      if ((t.foot_field - c).norm() <= dist + p_.hand_min_depth_m) continue;
      t.state = Spot::State::hand;
      ++r_.stats.hands;
    }
  };
  // Spots whose foot is cut by the bottom border belong to a robot closer than the image shows:
  // they ban the hand area (and the spots under its torso) as well, and are not output anyway.
  order_.clear();
  for (size_t i = 0; i < r_.spots.size(); ++i) {
    const Spot& s = r_.spots[i];
    if (s.state == Spot::State::kept || s.state == Spot::State::buffered ||
        (s.state == Spot::State::no_foot && s.foot_at_border && s.foot_valid))
      order_.push_back(static_cast<int>(i));
  }
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    const Spot& sa = r_.spots[static_cast<size_t>(a)];
    const Spot& sb = r_.spots[static_cast<size_t>(b)];
    return sa.foot_y != sb.foot_y ? sa.foot_y > sb.foot_y : sa.x < sb.x;
  });
  // Upper image: the lowest spots of close robots were in the last lower image. Their obstacles,
  // moved by odometry like stitch candidates, ban first (§2.2 hand removal across the cameras).
  if (camera == 0) {
    for (const StitchCandidate& sc : lower_seen_) {
      const double age_s = std::abs(static_cast<double>(static_cast<int64_t>(stamp_ns - sc.stamp_ns))) * 1e-9;
      if (age_s > p_.stitch_max_age_s) continue;
      const Eigen::Vector2d foot = odometry.to_robot(sc.odometry.to_field(sc.foot_robot));
      const auto px = geometry::field_to_image(cm, foot);
      if (!px) continue;
      const double x_ref = std::clamp(px->x(), 0.0, img.width - 1.0);
      ban(foot, sc.width_m / 2, x_ref, img.height + 1, 0);
    }
  }
  int last_foot = -1, last_x = -1;
  for (size_t a = 0; a < order_.size(); ++a) {
    const Spot& s = r_.spots[static_cast<size_t>(order_[a])];
    if (s.state == Spot::State::hand) continue;
    if (s.foot_y == last_foot && s.x == last_x) continue;  // same ban area as the previous spot
    last_foot = s.foot_y;
    last_x = s.x;
    ban(s.foot_field, 0.0, s.x, s.foot_y, a + 1);
  }
}

bool Detector::add_obstacle(const Obstacle& o)
{
  if (r_.obstacles.size() < static_cast<size_t>(max_obstacles)) {
    r_.obstacles.push_back(o);
    return true;
  }
  // Full: keep the nearest.
  auto far = std::max_element(r_.obstacles.begin(), r_.obstacles.end(), [](const Obstacle& a, const Obstacle& b) {
    return a.foot_field.squaredNorm() < b.foot_field.squaredNorm();
  });
  if (far->foot_field.squaredNorm() <= o.foot_field.squaredNorm()) return false;
  *far = o;
  return true;
}

}  // namespace naostack::visual_obstacles
