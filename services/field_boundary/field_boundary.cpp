#include "services/field_boundary/field_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace naostack::field_boundary {

namespace {

// Most scanlines per image: the message holds at most 160 points (nao.idl MAX_BOUNDARY_POINTS).
constexpr int kMaxScanlines = 160;

// (b - a) x (c - a) in image coordinates (y down): < 0 when c lies above the line a->b (for a
// left of b), > 0 below, 0 on it.
inline float cross(const Point& a, const Point& b, const Point& c)
{
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

}  // namespace

const runtime::ParamTable<Params>& params_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<Params>()
          .number("scan_spacing_px", &Params::scan_spacing_px, at_least(1), "px",
                  "horizontal distance of the bottom-up scanlines (§3)")
          .number("green_reward", &Params::green_reward, at_least(1), "", "score per green pixel (§3: 1)")
          .number("non_green_penalty", &Params::non_green_penalty, at_least(0), "",
                  "score lost per non-green pixel up to far_distance_m (§3: 1)")
          .number("far_non_green_penalty", &Params::far_non_green_penalty, at_least(0), "",
                  "score lost per non-green pixel projecting beyond far_distance_m (§3: higher, B-Human 2)")
          .number("far_distance_m", &Params::far_distance_m, above(0), "m",
                  "pixels projecting beyond this cost far_non_green_penalty (§3: 3.5)")
          .number("horizon_margin_px", &Params::horizon_margin_px, at_least(0), "px",
                  "scanlines end this many rows below the horizon (§3: below the horizon only)")
          .number("max_hull_iterations", &Params::max_hull_iterations, in(1, kMaxScanlines), "",
                  "hulls computed, each without the previous worst point (§3, Reinhardt 3.5.4)")
          .number("hull_above_px", &Params::hull_above_px, at_least(0), "px",
                  "a spot this far above a hull counts as near it (best hull, §3)")
          .number("hull_below_px", &Params::hull_below_px, at_least(0), "px",
                  "a spot this far below a hull counts as near it (best hull, §3)")
          .number("min_spots", &Params::min_spots, at_least(2), "spots",
                  "fewer boundary spots: the boundary is invalid")
          .number("lower_min_green_below", &Params::lower_min_green_below, at_least(0), "px",
                  "green pixels needed in the 1.5x run under a lower-camera spot or a kept carried one (B-Human 2013)")
          .flag("use_lower_camera", &Params::use_lower_camera,
                "carry lower-camera boundaries into the next upper image through odometry (§3)")
          .number("carry_max_age_s", &Params::carry_max_age_s, at_least(0), "s",
                  "a carried lower-camera boundary older than this is dropped")
          .number("naive_min_green_run", &Params::naive_min_green_run, at_least(1), "px",
                  "baseline only (eval, perceive --naive): first run of this many green pixels from the top")
          .number("min_field_share", &Params::min_field_share, in(0, 1), "",
                  "less green than this among the pixels below the best hull (to the bottom): no field, no boundary")
          .number("spot_solid_green_px", &Params::spot_solid_green_px, at_least(1), "px",
                  "a scanline's spot moves down to the first row starting this many green pixels (1: never)")
          .number("spot_solid_max_px", &Params::spot_solid_max_px, at_least(0), "px",
                  "...at most this far; no such row within it: the spot stays")
          .number("end_max_bend", &Params::end_max_bend, at_least(0), "px/px",
                  "a hull end segment bending more than this from the hull's course before it may be an occluder")
          .number("end_min_support", &Params::end_min_support, in(0, 1), "",
                  "...and is one when fewer than this share of the spots in its columns lie near it")
          .number("end_baseline_px", &Params::end_baseline_px, at_least(1), "px",
                  "the hull's course before an end: its slope over this many columns")
          .number("end_max_span_px", &Params::end_max_span_px, at_least(0), "px",
                  "an end replaced so reaches at most this far in from the outermost spot");
  return t;
}

void validate(const Params& p)
{
  if (const std::string what = params_table().check(p); !what.empty()) {
    throw std::invalid_argument("field_boundary parameter " + what);
  }
}

ColumnScore score_column(const uint8_t* green, int n, int start_row, int far_row, int initial_score, const Params& p)
{
  int score = initial_score;
  // A spot must score above 0 (and above a positive start): a deficit carried in from the lower
  // camera has to be paid back first.
  ColumnScore best{start_row + 1, std::max(0, initial_score)};
  bool found = false;
  for (int i = 0; i < n; ++i) {
    const int row = start_row - i;
    if (green[i]) {
      score += p.green_reward;
      // Ties go to the upper row: a field line (non-green, then green again) is skipped once the
      // green above it pays back its penalty (§3).
      if (score > best.score || (found && score == best.score)) {
        best = {row, score};
        found = true;
      }
    } else {
      score -= row < far_row ? p.far_non_green_penalty : p.non_green_penalty;
    }
  }
  return best;
}

int solid_green_index(const uint8_t* green, int i, const Params& p)
{
  // green[i] is the spot's pixel, green[i - k] the k-th pixel below it.
  const int need = p.spot_solid_green_px;
  if (need <= 1) return i;
  for (int j = i; j >= need - 1 && i - j <= p.spot_solid_max_px; --j) {
    int k = 0;
    while (k < need && green[j - k]) ++k;
    if (k == need) return j;
  }
  return i;
}

void upper_hull(const std::vector<Point>& sorted, std::vector<Point>& hull)
{
  hull.clear();
  for (const Point& q : sorted) {
    if (!hull.empty() && hull.back().x() == q.x()) {
      // Same column: keep the upper point (smaller row).
      if (q.y() >= hull.back().y()) continue;
      hull.pop_back();
    }
    // Pop while the last point lies on or below the segment from its predecessor to q.
    while (hull.size() >= 2 && cross(hull[hull.size() - 2], q, hull.back()) >= 0) hull.pop_back();
    hull.push_back(q);
  }
}

int worst_hull_point(const std::vector<Point>& hull)
{
  const int n = static_cast<int>(hull.size());
  if (n == 0) return -1;
  if (n == 1) return 0;
  const float first = std::abs(hull[1].y() - hull[0].y());
  const float last = std::abs(hull[static_cast<size_t>(n - 1)].y() - hull[static_cast<size_t>(n - 2)].y());
  int worst = first >= last ? 0 : n - 1;
  float worst_d = std::max(first, last);
  for (int i = 1; i + 1 < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const float d = std::abs(hull[k].y() - hull[k - 1].y()) + std::abs(hull[k + 1].y() - hull[k].y());
    if (d > worst_d) {
      worst_d = d;
      worst = i;
    }
  }
  return worst;
}

double polyline_row(const std::vector<Point>& hull, double x)
{
  if (hull.empty()) return 0.0;
  if (hull.size() == 1) return hull[0].y();
  size_t i = 1;
  while (i + 1 < hull.size() && hull[i].x() < x) ++i;
  const Point& a = hull[i - 1];
  const Point& b = hull[i];
  const double dx = b.x() - a.x();
  if (std::abs(dx) < 1e-9) return std::min(a.y(), b.y());
  return a.y() + (x - a.x()) * (b.y() - a.y()) / dx;
}

int hull_score(const std::vector<Point>& hull, const std::vector<Point>& spots, int above_px, int below_px)
{
  int n = 0;
  for (const Point& s : spots) {
    const double d = s.y() - polyline_row(hull, s.x());  // > 0: spot below the hull
    if (d <= below_px && -d <= above_px) ++n;
  }
  return n;
}

double hull_row(const std::vector<Point>& hull, double x)
{
  // Beyond the outermost spots nothing was measured: hold the end row rather than follow a
  // possibly steep end segment out of the image.
  if (x <= hull.front().x()) return hull.front().y();
  if (x >= hull.back().x()) return hull.back().y();
  return polyline_row(hull, x);
}

namespace {

// The right end of straighten_ends on a hull along u (u = x for the right end; for the left end
// the hull is mirrored, u = -x, and `side` -1 mirrors the spots the same way).
bool straighten_right_end(std::vector<Point>& hull, const std::vector<Point>& spots, const Params& p, int side)
{
  const int n = static_cast<int>(hull.size());
  if (n < 3) return false;
  const Point e = hull.back();
  // Spots in the columns after hull point i, and those near the hull there.
  auto unsupported = [&](const Point& a) {
    int under = 0, near = 0;
    for (const Point& s : spots) {
      const float u = side * s.x();
      if (u <= a.x() || u > e.x()) continue;
      ++under;
      const double d = s.y() - polyline_row(hull, u);
      if (d <= p.hull_below_px && -d <= p.hull_above_px) ++near;
    }
    return under <= 2 || near < p.end_min_support * under;
  };
  // The innermost hull point where the hull bends away from its course and what follows is not
  // measured; the points after it go, the end column is reached along the course.
  for (int i = 1; i + 1 < n; ++i) {
    const Point a = hull[static_cast<size_t>(i)];
    if (e.x() - a.x() > p.end_max_span_px) continue;
    const float from = std::max(hull.front().x(), a.x() - static_cast<float>(p.end_baseline_px));
    if (from >= a.x()) continue;
    const double course = (a.y() - polyline_row(hull, from)) / (a.x() - from);
    const Point& next = hull[static_cast<size_t>(i + 1)];
    const double bend = (next.y() - a.y()) / (next.x() - a.x()) - course;
    if (bend <= p.end_max_bend || !unsupported(a)) continue;
    hull.resize(static_cast<size_t>(i + 1));
    hull.emplace_back(e.x(), static_cast<float>(a.y() + course * (e.x() - a.x())));
    return true;
  }
  return false;
}

void mirror(std::vector<Point>& hull)
{
  std::reverse(hull.begin(), hull.end());
  for (Point& q : hull) q.x() = -q.x();
}

}  // namespace

int straighten_ends(std::vector<Point>& hull, const std::vector<Point>& spots, const Params& p)
{
  int changed = straighten_right_end(hull, spots, p, 1) ? 1 : 0;
  mirror(hull);
  changed += straighten_right_end(hull, spots, p, -1) ? 1 : 0;
  mirror(hull);
  return changed;
}

double Boundary::row_at(double x, int height) const
{
  if (!valid || hull.empty()) return height;
  return hull_row(hull, x);
}

void LowerCameraMemory::remember(const std::vector<Point>& hull_field_m, const geometry::Pose2& odometry,
                                 uint64_t stamp_ns)
{
  points_.assign(hull_field_m.begin(), hull_field_m.end());
  pose_ = odometry;
  stamp_ns_ = stamp_ns;
}

const std::vector<Point>& LowerCameraMemory::carried(const geometry::Pose2& odometry, uint64_t stamp_ns,
                                                     double max_age_s)
{
  moved_.clear();
  if (points_.empty()) return moved_;
  const double age_s = stamp_ns >= stamp_ns_ ? (stamp_ns - stamp_ns_) * 1e-9 : (stamp_ns_ - stamp_ns) * 1e-9;
  if (age_s > max_age_s) return moved_;
  // Robot frame then -> odometry frame -> robot frame now (B-Human: odometry offset since the
  // lower image).
  for (const Point& p : points_) {
    const Eigen::Vector2d world = pose_.to_field(p.cast<double>());
    moved_.push_back(odometry.to_robot(world).cast<float>());
  }
  return moved_;
}

FieldBoundaryDetector::FieldBoundaryDetector(const Params& p, const color::GreenClassifier& green)
    : p_(p), green_(green)
{
  validate(p_);
  lines_.reserve(kMaxScanlines);
  column_.resize(4096);
  carried_img_.reserve(256);
  work_.reserve(kMaxScanlines);
  out_.spots.reserve(kMaxScanlines);
  out_.hull.reserve(kMaxScanlines);
  out_.hull_field_m.reserve(kMaxScanlines);
  hulls_.resize(static_cast<size_t>(p_.max_hull_iterations));
  for (auto& h : hulls_) h.reserve(kMaxScanlines);
}

void FieldBoundaryDetector::plan_scanlines(const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                           geometry::CameraId camera, const std::vector<Point>* carried)
{
  lines_.clear();
  const int spacing = std::max(p_.scan_spacing_px, (img.width + kMaxScanlines - 1) / kMaxScanlines);
  const int bottom = img.height - 1;

  // Lower-camera boundary carried into this (upper) image: projected, then its upper hull.
  carried_img_.clear();
  if (camera == geometry::CameraId::Upper && carried && p_.use_lower_camera) {
    for (const Point& f : *carried) {
      const auto px = geometry::field_to_image(cm, Eigen::Vector2d(f.cast<double>()));
      if (px && carried_img_.size() < carried_img_.capacity()) carried_img_.emplace_back(px->cast<float>());
    }
    std::sort(carried_img_.begin(), carried_img_.end(), [](const Point& a, const Point& b) { return a.x() < b.x(); });
    upper_hull(carried_img_, work_);
    carried_img_.assign(work_.begin(), work_.end());
    if (carried_img_.size() < 2) carried_img_.clear();
  }
  out_.carried_points = static_cast<int>(carried_img_.size());

  for (int x = spacing / 2; x < img.width && static_cast<int>(lines_.size()) < kMaxScanlines; x += spacing) {
    const double u = x + 0.5;
    ScanLine l{x, bottom, 0, 0, 0};
    // §3: only below the horizon.
    const auto h = geometry::horizon_row(cm, u);
    if (h) l.end_row = std::max(0, static_cast<int>(std::ceil(*h)) + p_.horizon_margin_px);
    if (!carried_img_.empty() && x >= carried_img_.front().x() && x <= carried_img_.back().x()) {
      const double r = polyline_row(carried_img_, u);
      if (r < bottom) {
        l.start_row = std::max(0, static_cast<int>(std::lround(r)));
      } else {
        // The own field ended below this image: the rows in between count as non-green.
        l.initial_score = -static_cast<int>(std::min(r - bottom, 4.0 * img.height)) * p_.non_green_penalty;
      }
    }
    // First row (from the top) that projects within far_distance_m. The ground distance shrinks
    // monotonically down a column below the horizon, and the row changes little from one
    // scanline to the next: walk from the previous scanline's row (a binary search for the first).
    auto near = [&](int row) {
      if (row >= img.height) return true;
      const auto g = geometry::image_to_field(cm, {u, row + 0.5});
      return g && g->norm() <= p_.far_distance_m;
    };
    int far = l.end_row;
    if (lines_.empty()) {
      int hi = img.height;
      while (far < hi) {
        const int mid = (far + hi) / 2;
        if (near(mid))
          hi = mid;
        else
          far = mid + 1;
      }
    } else {
      far = std::clamp(lines_.back().far_row, l.end_row, img.height);
      if (near(far)) {
        while (far > l.end_row && near(far - 1)) --far;
      } else {
        while (far < img.height && !near(far)) ++far;
      }
    }
    l.far_row = far;
    lines_.push_back(l);
  }
}

bool FieldBoundaryDetector::field_under(const color::YuyvView& img, int x, int row, bool full_count) const
{
  // B-Human 2013's minGreenCount: lower_min_green_below green pixels in the 1.5x as many rows from
  // `row` down. Fewer rows left in the image: full_count still asks for the whole count, otherwise
  // the same share of the rows there are.
  if (p_.lower_min_green_below <= 0) return true;
  const int run = p_.lower_min_green_below + p_.lower_min_green_below / 2;
  const int rows = std::min(run, img.height - row);
  const int need = full_count ? p_.lower_min_green_below : p_.lower_min_green_below * rows / run;
  int g = 0;
  for (int r = row; r < row + rows; ++r) g += green_.is_green(img, x, r) ? 1 : 0;
  return g >= need;
}

void FieldBoundaryDetector::start_result(geometry::CameraId camera)
{
  // Cleared, not reassigned: the vectors keep their capacity (no allocation per image).
  out_.valid = false;
  out_.camera = camera;
  out_.spots.clear();
  out_.hull.clear();
  out_.hull_field_m.clear();
  out_.hulls_computed = 0;
  out_.best_hull = -1;
  out_.best_hull_score = 0;
  out_.carried_points = 0;
  out_.straightened_ends = 0;
  out_.field_share = 0;
}

const Boundary& FieldBoundaryDetector::detect(const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                              geometry::CameraId camera, const std::vector<Point>* carried)
{
  start_result(camera);
  if (!img.valid() || !cm.valid) return out_;
  if (static_cast<size_t>(img.height) > column_.size()) column_.resize(static_cast<size_t>(img.height));

  plan_scanlines(img, cm, camera, carried);
  const bool lower = camera == geometry::CameraId::Lower;
  for (const ScanLine& l : lines_) {
    const int n = l.start_row - l.end_row + 1;
    if (n <= 0) continue;
    // Classify the column bottom-up; the score needs every pixel once.
    const int luma = (l.x & 1) * 2;
    const uint8_t* m = img.row(l.start_row) + (l.x & ~1) * 2;
    for (int i = 0; i < n; ++i, m -= img.stride) column_[static_cast<size_t>(i)] = green_.is_green(m[luma], m[1], m[3]);
    const ColumnScore s = score_column(column_.data(), n, l.start_row, l.far_row, l.initial_score, p_);
    int row = s.spot_row;
    bool kept_carried = false;
    if (row > l.start_row) {
      // No green paid off. A scan started at a carried lower-camera boundary inside the image
      // keeps that boundary as its spot (B-Human 2013); otherwise this column has no field.
      if (l.start_row < img.height - 1 && l.initial_score == 0) {
        row = l.start_row;
        kept_carried = true;
      } else {
        continue;
      }
    }
    // A spot needs real field under it (B-Human 2013's minGreenCount over 1.5x that many
    // pixels). Lower camera: the robot's own body and feet are non-green blobs near the bottom.
    // A kept carried boundary: the lower camera's hull is where its visible field ended; at a
    // close robot spanning both cameras it bridges over the robot's feet and legs, so the
    // carried ground points lie behind them and fall on the robot's body in this image, robot
    // above and below. Not the field's edge, so no spot: the hull bridges the column instead.
    // A carried row in the last few image rows has fewer rows under it than the run: the same
    // share of them must be green (lower camera: as before, the full count).
    if ((lower || kept_carried) && !field_under(img, l.x, row, lower)) continue;
    // A blurred or mixed edge: the spot goes down to where the carpet's green is solid (step 1b).
    if (!kept_carried) row = l.start_row - solid_green_index(column_.data(), l.start_row - row, p_);
    out_.spots.emplace_back(static_cast<float>(l.x), static_cast<float>(row));
  }
  fit_hull(img, cm);
  return out_;
}

HullChoice choose_hull(const std::vector<Point>& spots, const Params& p, std::vector<Point>& work,
                       std::vector<std::vector<Point>>& hulls)
{
  HullChoice c;
  if (hulls.size() < static_cast<size_t>(p.max_hull_iterations))
    hulls.resize(static_cast<size_t>(p.max_hull_iterations));
  work.assign(spots.begin(), spots.end());
  for (; c.computed < p.max_hull_iterations && work.size() >= 2; ++c.computed) {
    auto& hull = hulls[static_cast<size_t>(c.computed)];
    upper_hull(work, hull);
    const float wx = hull[static_cast<size_t>(worst_hull_point(hull))].x();
    for (auto it = work.begin(); it != work.end(); ++it) {
      if (it->x() == wx) {
        work.erase(it);
        break;
      }
    }
  }
  // §3: "The best hull is the one with the most spots in near proximity"; ties: the earlier
  // hull (fewer spots removed).
  for (int i = 0; i < c.computed; ++i) {
    const int score = hull_score(hulls[static_cast<size_t>(i)], spots, p.hull_above_px, p.hull_below_px);
    if (score > c.score) {
      c.score = score;
      c.best = i;
    }
  }
  return c;
}

void FieldBoundaryDetector::fit_hull(const color::YuyvView& img, const geometry::CameraMatrix& cm)
{
  if (static_cast<int>(out_.spots.size()) < p_.min_spots) return;
  const HullChoice c = choose_hull(out_.spots, p_, work_, hulls_);
  out_.hulls_computed = c.computed;
  out_.best_hull = c.best;
  out_.best_hull_score = c.score;
  if (c.best < 0) return;
  const auto& best = hulls_[static_cast<size_t>(c.best)];
  out_.hull.assign(best.begin(), best.end());
  out_.straightened_ends = straighten_ends(out_.hull, out_.spots, p_);
  // Field under the hull: every scanline's pixels from the hull to the image's bottom (also below
  // a scan that started at a carried lower-camera boundary: that is where the field was seen).
  long green = 0, total = 0;
  for (const ScanLine& l : lines_) {
    const int top = std::max(l.end_row, static_cast<int>(std::lround(hull_row(out_.hull, l.x))));
    if (top >= img.height) continue;
    green += green_.count_green_column(img, l.x, top, img.height);
    total += img.height - top;
  }
  out_.field_share = total > 0 ? static_cast<double>(green) / static_cast<double>(total) : 0.0;
  if (out_.field_share < p_.min_field_share) return;
  for (const Point& q : out_.hull) {
    const auto f = geometry::image_to_field(cm, {q.x() + 0.5, q.y() + 0.5});
    if (f) out_.hull_field_m.emplace_back(f->cast<float>());
  }
  out_.valid = true;
}

const Boundary& FieldBoundaryDetector::detect_naive(const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                                    geometry::CameraId camera)
{
  start_result(camera);
  if (!img.valid() || !cm.valid) return out_;
  plan_scanlines(img, cm, camera, nullptr);
  for (const ScanLine& l : lines_) {
    // Top-down from the horizon: the first run of naive_min_green_run green pixels.
    int run = 0;
    for (int r = l.end_row; r <= l.start_row; ++r) {
      if (green_.is_green(img, l.x, r)) {
        if (++run >= p_.naive_min_green_run) {
          out_.spots.emplace_back(static_cast<float>(l.x), static_cast<float>(r - run + 1));
          break;
        }
      } else {
        run = 0;
      }
    }
  }
  if (static_cast<int>(out_.spots.size()) < p_.min_spots) return out_;
  out_.hull.assign(out_.spots.begin(), out_.spots.end());
  for (const Point& q : out_.hull) {
    const auto f = geometry::image_to_field(cm, {q.x() + 0.5, q.y() + 0.5});
    if (f) out_.hull_field_m.emplace_back(f->cast<float>());
  }
  out_.valid = true;
  return out_;
}

int first_row_below_horizon(const geometry::CameraMatrix& cm, int x, int height)
{
  const auto h = geometry::horizon_row(cm, x + 0.5);
  return h ? static_cast<int>(std::ceil(*h)) + 1 : height;
}

int first_row_below_hull(const std::vector<Point>& hull, int x)
{
  return static_cast<int>(std::ceil(hull_row(hull, x + 0.5))) + 3;
}

ModelledBoundary detect_with_field_color(FieldBoundaryDetector& detector, color::FieldColorEstimator& estimator,
                                         const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                         geometry::CameraId camera)
{
  ModelledBoundary out;
  out.boundary.camera = camera;
  out.field_color = estimator.estimate(
      img, [&](int x) { return first_row_below_horizon(cm, x, img.height); }, &out.why);
  if (!out.field_color.field) return out;
  detector.set_classifier(color::classifier_from(out.field_color));
  const Boundary& first = detector.detect(img, cm, camera);
  if (first.valid) {
    // As the node does: the region below the boundary. `first` stays as it is until the next
    // detect(): the estimator does not touch the detector, so no copy of the hull.
    std::string why;
    const color::FieldColor again = estimator.estimate(
        img, [&](int x) { return first_row_below_hull(first.hull, x); }, &why);
    if (again.field) {
      out.field_color = again;
      detector.set_classifier(color::classifier_from(again));
    }
  }
  out.boundary = detector.detect(img, cm, camera);
  return out;
}

}  // namespace naostack::field_boundary
