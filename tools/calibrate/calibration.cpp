#include "tools/calibrate/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "services/common/color/green_classifier.hpp"
#include "services/runtime/params.hpp"

namespace naostack::calibrate {

namespace geo = naostack::geometry;

namespace {

constexpr double kRadPerDeg = M_PI / 180.0;
constexpr double kLineWidthM = 0.05;

std::string num(double v)
{
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// Seen points of one kind in 8 px cells, for nearest-point queries.
class PointGrid {
public:
  PointGrid(const std::vector<Eigen::Vector2d>& pts, int width, int height)
      : pts_(pts), cols_(width / kCell + 1), rows_(height / kCell + 1), cells_(static_cast<size_t>(cols_ * rows_))
  {
    for (size_t i = 0; i < pts.size(); ++i) {
      const int c = std::clamp(static_cast<int>(pts[i].x()) / kCell, 0, cols_ - 1);
      const int r = std::clamp(static_cast<int>(pts[i].y()) / kCell, 0, rows_ - 1);
      cells_[static_cast<size_t>(r * cols_ + c)].push_back(static_cast<int>(i));
    }
  }
  // Index of the nearest point within radius, or -1.
  int nearest(const Eigen::Vector2d& p, double radius, double* dist = nullptr) const
  {
    const int c0 = static_cast<int>(std::floor((p.x() - radius) / kCell)),
              c1 = static_cast<int>(std::floor((p.x() + radius) / kCell));
    const int r0 = static_cast<int>(std::floor((p.y() - radius) / kCell)),
              r1 = static_cast<int>(std::floor((p.y() + radius) / kCell));
    int best = -1;
    double bd = radius * radius;
    for (int r = std::max(r0, 0); r <= std::min(r1, rows_ - 1); ++r)
      for (int c = std::max(c0, 0); c <= std::min(c1, cols_ - 1); ++c)
        for (const int i : cells_[static_cast<size_t>(r * cols_ + c)]) {
          const double d = (pts_[static_cast<size_t>(i)] - p).squaredNorm();
          if (d <= bd) bd = d, best = i;
        }
    if (dist) *dist = std::sqrt(bd);
    return best;
  }
  const Eigen::Vector2d& at(int i) const { return pts_[static_cast<size_t>(i)]; }

private:
  static constexpr int kCell = 8;
  const std::vector<Eigen::Vector2d>& pts_;
  int cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

// A ground point of the field model (robot frame) with the direction of its line.
struct Sample {
  Eigen::Vector2d ground;
  Eigen::Vector2d dir;
  bool border = false;
};

void sample_segments(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& segs, const geo::Pose2& place,
                     const geo::CameraMatrix& cm, bool border, double max_range, double spacing_px,
                     std::vector<Sample>& out)
{
  for (const auto& [fa, fb] : segs) {
    const Eigen::Vector2d a = place.to_robot(fa), b = place.to_robot(fb);
    const double len = (b - a).norm();
    if (len < 1e-9) continue;
    const Eigen::Vector2d dir = (b - a) / len;
    const int steps = std::max(1, static_cast<int>(len / 0.005));
    Eigen::Vector2d last(-1e9, -1e9);
    for (int i = 0; i <= steps; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
      if (p.x() < 0.05 || p.norm() > max_range) continue;
      const auto px = geo::field_to_image(cm, p);
      if (!px || px->x() < 1 || px->y() < 1 || px->x() > cm.intrinsics.width - 1 || px->y() > cm.intrinsics.height - 1)
        continue;
      if ((*px - last).norm() < spacing_px) continue;
      last = *px;
      out.push_back({p, dir, border});
    }
  }
}

std::vector<Sample> model_samples(const Shot& s, const eval_real::FieldModel& f, const geo::CameraMatrix& cm,
                                  const Options& o, bool with_border)
{
  std::vector<Sample> out;
  sample_segments(f.lines, s.place, cm, false, o.max_range_m, o.sample_spacing_px, out);
  if (with_border) sample_segments(f.carpet_edge, s.place, cm, true, 1e9, o.sample_spacing_px, out);
  return out;
}

// The free corrections: a name and the member it sets.
struct Param {
  std::string name;
  double& (*ref)(geo::ExtrinsicCalibration&);
};

std::vector<Param> free_params(const std::vector<Shot>& shots, bool body)
{
  bool cams[2] = {false, false};
  for (const auto& s : shots) cams[s.camera == geo::CameraId::Upper ? 0 : 1] = true;
  std::vector<Param> p;
  if (cams[0]) {
    p.push_back({"upper.roll", [](geo::ExtrinsicCalibration& c) -> double& { return c.upper.roll_rad; }});
    p.push_back({"upper.pitch", [](geo::ExtrinsicCalibration& c) -> double& { return c.upper.pitch_rad; }});
    p.push_back({"upper.yaw", [](geo::ExtrinsicCalibration& c) -> double& { return c.upper.yaw_rad; }});
  }
  if (cams[1]) {
    p.push_back({"lower.roll", [](geo::ExtrinsicCalibration& c) -> double& { return c.lower.roll_rad; }});
    p.push_back({"lower.pitch", [](geo::ExtrinsicCalibration& c) -> double& { return c.lower.pitch_rad; }});
    p.push_back({"lower.yaw", [](geo::ExtrinsicCalibration& c) -> double& { return c.lower.yaw_rad; }});
  }
  if (body) {
    p.push_back({"body_roll", [](geo::ExtrinsicCalibration& c) -> double& { return c.body_roll_rad; }});
    p.push_back({"body_pitch", [](geo::ExtrinsicCalibration& c) -> double& { return c.body_pitch_rad; }});
  }
  return p;
}

geo::ExtrinsicCalibration with(const geo::ExtrinsicCalibration& base, const std::vector<Param>& ps,
                               const Eigen::VectorXd& x)
{
  geo::ExtrinsicCalibration c = base;
  for (size_t k = 0; k < ps.size(); ++k) ps[k].ref(c) = x(static_cast<Eigen::Index>(k));
  return c;
}

// One matched sample: residual n . (project(ground) - q).
struct Match {
  size_t shot;
  Eigen::Vector2d ground;
  Eigen::Vector2d normal;
  Eigen::Vector2d seen;
  double weight;
};

double cauchy_rho(double r, double c)
{
  return 0.5 * c * c * std::log1p((r / c) * (r / c));
}
double cauchy_w(double r, double c)
{
  return 1.0 / (1.0 + (r / c) * (r / c));
}

double residual_of(const geo::CameraMatrix& cm, const Match& m, bool* ok)
{
  const auto px = geo::field_to_image(cm, m.ground);
  if (!px) {
    *ok = false;
    return 0;
  }
  return m.normal.dot(*px - m.seen);
}

}  // namespace

Detectors Detectors::load(const std::filesystem::path& config_dir)
{
  Detectors d;
  d.field_color = color::field_color_table().read(runtime::Params::load(config_dir / "field_color.yaml"));
  const auto fb = runtime::Params::load(config_dir / "field_boundary.yaml");
  d.boundary = field_boundary::params_table().read(fb);
  d.green = color::read_green_box(fb, "green");
  return d;
}

geo::CameraMatrix shot_camera_matrix(const Shot& s, const geo::ExtrinsicCalibration& c)
{
  return geo::camera_matrix(s.camera, s.joints, s.torso_angle_x_rad, s.torso_angle_y_rad, c,
                            geo::Intrinsics::nao_v6(s.image.width, s.image.height));
}

Seen see(const Shot& shot, const Detectors& d, const Options& o, const geo::CameraMatrix& nominal)
{
  const auto& img = shot.image;
  if (!img.valid()) throw std::runtime_error(shot.name + ": no image data");
  if (!((img.width == 640 && img.height == 480) || (img.width == 1280 && img.height == 960)))
    throw std::runtime_error(shot.name + ": image is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             ", a NAO V6 camera image is 640x480 (or 1280x960)");
  Seen seen;
  color::FieldColorEstimator est(d.field_color);
  field_boundary::FieldBoundaryDetector det(d.boundary, color::GreenClassifier(d.green));
  const auto mb = field_boundary::detect_with_field_color(det, est, img, nominal, shot.camera);
  if (!mb.field_color.field)
    throw std::runtime_error(shot.name + ": no field colour found (" + mb.why +
                             "): the image must show the field below the horizon of its pose");
  seen.field_color = mb.field_color;
  const int w = img.width, h = img.height;

  // Seen border: the boundary hull every 4 columns, where it is not clipped at the image top.
  const auto& b = mb.boundary;
  if (b.valid && b.hull.size() >= 2) {
    for (int x = static_cast<int>(b.hull.front().x()); x <= static_cast<int>(b.hull.back().x()); x += 4) {
      const double row = b.row_at(x, h);
      if (row > 2 && row < h - 2) seen.border_points.emplace_back(x + 0.5, row);
    }
  }

  // Line points: bright, uncoloured runs with field colour on both sides.
  const color::GreenClassifier green = color::classifier_from(mb.field_color);
  std::vector<uint8_t> cls(static_cast<size_t>(w * h));  // 1 field, 2 bright, 0 other
  const double bright_luma = mb.field_color.luma_ref + o.line_luma_margin;
  std::vector<uint8_t> row(static_cast<size_t>(w));
  for (int r = 0; r < h; ++r) {
    green.classify_row(img, r, row.data());
    for (int x = 0; x < w; ++x) {
      uint8_t c = row[static_cast<size_t>(x)] ? 1 : 0;
      if (!c && img.y(x, r) >= bright_luma) c = 2;
      cls[static_cast<size_t>(r * w + x)] = c;
    }
  }
  auto at = [&](int x, int r) { return cls[static_cast<size_t>(r * w + x)]; };
  auto max_run = [&](double expected) { return o.line_width_factor * expected + 3.0; };
  // A candidate is a maximal run of pixels that are not field colour, with field colour just
  // before and after it (not the image edge); it is a line crossing when it is no wider than a
  // line there and mostly bright (a line's texture and blur leave some pixels below the rule).
  // A line is never narrower than its width along a row or column (oblique ones are wider), so
  // runs much narrower than that are carpet texture or speckles of sunlight, not a line.
  auto accept = [&](int len, int bright, double expected) {
    return expected > 0 && len <= max_run(expected) && len >= o.line_min_width_factor * expected &&
           bright * 10 >= len * 6;
  };
  std::vector<Eigen::Vector2d> row_pts, col_pts;
  // Row scans: lines crossing the row.
  for (int r = 0; r < h; ++r) {
    for (int x = 1; x < w;) {
      if (at(x, r) == 1 || at(x - 1, r) != 1) {
        ++x;
        continue;
      }
      int x1 = x, bright = 0;
      while (x1 < w && at(x1, r) != 1) bright += at(x1++, r) == 2 ? 1 : 0;
      if (x1 >= w) break;  // runs into the image edge
      const double u = 0.5 * (x + x1);
      if (accept(x1 - x, bright, geo::line_width_px(nominal, r + 0.5, kLineWidthM, u)))
        row_pts.emplace_back(u, r + 0.5);
      x = x1;
    }
  }
  // Column scans: lines crossing the column.
  for (int x = 0; x < w; ++x) {
    for (int r = 1; r < h;) {
      if (at(x, r) == 1 || at(x, r - 1) != 1) {
        ++r;
        continue;
      }
      int r1 = r, bright = 0;
      while (r1 < h && at(x, r1) != 1) bright += at(x, r1++) == 2 ? 1 : 0;
      if (r1 >= h) break;
      const double v = 0.5 * (r + r1);
      const auto g0 = geo::image_to_field(nominal, {x + 0.5, v - 0.5});
      const auto g1 = geo::image_to_field(nominal, {x + 0.5, v + 0.5});
      const double ds = g0 && g1 ? (*g0 - *g1).norm() : 0.0;
      if (accept(r1 - r, bright, ds > 1e-9 ? kLineWidthM / ds : 0.0)) col_pts.emplace_back(x + 0.5, v);
      r = r1;
    }
  }
  // A line continues: a row scan's centre has another in the row above or below within 2 px, a
  // column scan's in the next column. Speckles of sunlight on the carpet pass the run test one
  // by one but seldom line up.
  auto keep_continued = [&](const std::vector<Eigen::Vector2d>& pts, bool rows) {
    std::vector<uint8_t> mark(static_cast<size_t>(w * h), 0);
    auto idx = [&](const Eigen::Vector2d& p) {
      return std::make_pair(std::clamp(static_cast<int>(p.x()), 0, w - 1),
                            std::clamp(static_cast<int>(p.y()), 0, h - 1));
    };
    for (const auto& p : pts) {
      const auto [x, y] = idx(p);
      mark[static_cast<size_t>(y * w + x)] = 1;
    }
    for (const auto& p : pts) {
      const auto [x, y] = idx(p);
      bool continued = false;
      for (const int side : {-1, 1})
        for (int d = -2; d <= 2 && !continued; ++d) {
          const int xx = rows ? x + d : x + side, yy = rows ? y + side : y + d;
          if (xx >= 0 && yy >= 0 && xx < w && yy < h && mark[static_cast<size_t>(yy * w + xx)]) continued = true;
        }
      if (continued) seen.line_points.push_back(p);
    }
  };
  keep_continued(row_pts, true);
  keep_continued(col_pts, false);
  if (static_cast<int>(seen.line_points.size()) < o.min_line_points)
    throw std::runtime_error(shot.name + ": no field lines found (" + std::to_string(seen.line_points.size()) +
                             " line points, at least " + std::to_string(o.min_line_points) +
                             " needed): take the image with field lines in view");
  return seen;
}

double line_residual(const Shot& s, const Seen& seen, const eval_real::FieldModel& field,
                     const geo::ExtrinsicCalibration& c, const Options& o, int* samples)
{
  const geo::CameraMatrix cm = shot_camera_matrix(s, c);
  const auto smp = model_samples(s, field, cm, o, false);
  const PointGrid grid(seen.line_points, s.image.width, s.image.height);
  double sum = 0;
  for (const auto& m : smp) {
    double d = o.truncate_px;
    const auto px = geo::field_to_image(cm, m.ground);
    if (px && grid.nearest(*px, o.truncate_px, &d) < 0) d = o.truncate_px;
    sum += std::min(d, o.truncate_px);
  }
  if (samples) *samples = static_cast<int>(smp.size());
  return smp.empty() ? o.truncate_px : sum / static_cast<double>(smp.size());
}

Result fit(const std::vector<Shot>& shots, const eval_real::FieldModel& field, const Detectors& d, const Options& o,
           const geo::ExtrinsicCalibration& start)
{
  if (shots.empty()) throw std::runtime_error("no images given: at least one image of the field is needed");
  Result res;
  std::vector<Seen> seen;
  for (const auto& s : shots) seen.push_back(see(s, d, o, shot_camera_matrix(s, start)));
  std::vector<PointGrid> line_grid, border_grid;
  for (size_t i = 0; i < shots.size(); ++i) {
    line_grid.emplace_back(seen[i].line_points, shots[i].image.width, shots[i].image.height);
    border_grid.emplace_back(seen[i].border_points, shots[i].image.width, shots[i].image.height);
  }

  const auto params = free_params(shots, o.fit_body);
  const auto n = static_cast<Eigen::Index>(params.size());
  Eigen::VectorXd x(n);
  {
    geo::ExtrinsicCalibration tmp = start;
    for (Eigen::Index k = 0; k < n; ++k) x(k) = params[static_cast<size_t>(k)].ref(tmp);
  }
  const double inv_prior = 1.0 / std::pow(o.prior_sigma_deg * kRadPerDeg, 2);

  auto associate = [&](const Eigen::VectorXd& xx, double gate) {
    std::vector<Match> ms;
    const auto c = with(start, params, xx);
    for (size_t i = 0; i < shots.size(); ++i) {
      const geo::CameraMatrix cm = shot_camera_matrix(shots[i], c);
      for (const auto& smp : model_samples(shots[i], field, cm, o, true)) {
        const auto p = geo::field_to_image(cm, smp.ground);
        const auto q = geo::field_to_image(cm, Eigen::Vector2d(smp.ground + 0.01 * smp.dir));
        if (!p || !q || (*q - *p).norm() < 1e-9) continue;
        const Eigen::Vector2d t = (*q - *p).normalized();
        const PointGrid& g = smp.border ? border_grid[i] : line_grid[i];
        const int j = g.nearest(*p, gate);
        if (j < 0) continue;
        ms.push_back({i, smp.ground, Eigen::Vector2d(-t.y(), t.x()), g.at(j), smp.border ? o.border_weight : 1.0});
      }
    }
    return ms;
  };
  auto cost = [&](const Eigen::VectorXd& xx, const std::vector<Match>& ms) {
    const auto c = with(start, params, xx);
    std::vector<geo::CameraMatrix> cms;
    for (const auto& s : shots) cms.push_back(shot_camera_matrix(s, c));
    double e = 0.5 * inv_prior * xx.squaredNorm();
    for (const auto& m : ms) {
      bool ok = true;
      const double r = residual_of(cms[m.shot], m, &ok);
      e += m.weight * (ok ? cauchy_rho(r, o.loss_px) : cauchy_rho(100.0, o.loss_px));
    }
    return e;
  };
  // Normal equations at xx: H (data part) and g.
  auto linearize = [&](const Eigen::VectorXd& xx, const std::vector<Match>& ms, Eigen::MatrixXd& H, Eigen::VectorXd& g,
                       double* rss) {
    H = Eigen::MatrixXd::Zero(n, n);
    g = Eigen::VectorXd::Zero(n);
    const double h = 1e-5;
    const auto c0 = with(start, params, xx);
    std::vector<geo::CameraMatrix> cm0;
    std::vector<std::vector<std::pair<geo::CameraMatrix, geo::CameraMatrix>>> cmk(shots.size());
    for (size_t i = 0; i < shots.size(); ++i) {
      cm0.push_back(shot_camera_matrix(shots[i], c0));
      for (Eigen::Index k = 0; k < n; ++k) {
        Eigen::VectorXd xp = xx, xm = xx;
        xp(k) += h;
        xm(k) -= h;
        cmk[i].emplace_back(shot_camera_matrix(shots[i], with(start, params, xp)),
                            shot_camera_matrix(shots[i], with(start, params, xm)));
      }
    }
    double s2 = 0;
    Eigen::VectorXd J(n);
    for (const auto& m : ms) {
      bool ok = true;
      const double r = residual_of(cm0[m.shot], m, &ok);
      if (!ok) continue;
      for (Eigen::Index k = 0; k < n; ++k) {
        bool okp = true, okm = true;
        const double rp = residual_of(cmk[m.shot][static_cast<size_t>(k)].first, m, &okp);
        const double rm = residual_of(cmk[m.shot][static_cast<size_t>(k)].second, m, &okm);
        J(k) = okp && okm ? (rp - rm) / (2 * h) : 0.0;
      }
      const double wgt = m.weight * cauchy_w(r, o.loss_px);
      H += wgt * J * J.transpose();
      g += wgt * J * r;
      s2 += wgt * r * r;
    }
    if (rss) *rss = s2;
  };

  double lambda = 1e-3;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  std::vector<Match> ms;
  int iter = 0;
  int still = 0;
  for (; iter < o.max_iterations; ++iter) {
    const double gate = std::max(o.gate_end_px, o.gate_start_px * std::pow(0.7, iter));
    ms = associate(x, gate);
    if (ms.size() < static_cast<size_t>(n) + 1) break;
    linearize(x, ms, H, g, nullptr);
    const Eigen::MatrixXd Hp = H + inv_prior * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd gp = g + inv_prior * x;
    const double e0 = cost(x, ms);
    bool accepted = false;
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    for (int tries = 0; tries < 10 && !accepted; ++tries) {
      Eigen::MatrixXd A = Hp;
      A.diagonal() += lambda * Hp.diagonal();
      step = A.ldlt().solve(-gp);
      if (cost(x + step, ms) < e0) {
        accepted = true;
        lambda = std::max(lambda / 3, 1e-7);
      } else {
        lambda *= 4;
      }
    }
    if (accepted) x += step;
    const bool at_end_gate = gate <= o.gate_end_px + 1e-9;
    if (at_end_gate && (!accepted || step.norm() < 1e-5)) {  // 0.0006 deg
      if (++still >= 2) break;
    } else {
      still = 0;
    }
  }
  res.iterations = iter;
  res.calibration = with(start, params, x);

  // Final matches and the figures.
  ms = associate(x, o.gate_end_px);
  double rss = 0;
  linearize(x, ms, H, g, &rss);
  res.matched = static_cast<int>(ms.size());
  if (res.matched < o.min_matched)
    throw std::runtime_error("only " + std::to_string(res.matched) +
                             " projected field points matched seen lines or "
                             "border within " +
                             num(o.gate_end_px) + " px (at least " + std::to_string(o.min_matched) +
                             " needed): is the robot's place on the field right, and the pose?");
  {
    std::vector<double> abs_r;
    const auto c = res.calibration;
    std::vector<geo::CameraMatrix> cms;
    for (const auto& s : shots) cms.push_back(shot_camera_matrix(s, c));
    for (const auto& m : ms) {
      bool ok = true;
      const double r = residual_of(cms[m.shot], m, &ok);
      if (ok) abs_r.push_back(std::abs(r));
    }
    std::sort(abs_r.begin(), abs_r.end());
    res.median_after_px = abs_r.empty() ? 0 : abs_r[abs_r.size() / 2];
  }
  const double dof = std::max<double>(1.0, static_cast<double>(ms.size()) - static_cast<double>(n));
  const Eigen::MatrixXd cov = (H + inv_prior * Eigen::MatrixXd::Identity(n, n)).inverse() * (rss / dof);
  for (Eigen::Index k = 0; k < n; ++k) {
    res.fitted.push_back(params[static_cast<size_t>(k)].name);
    res.sigma_deg.push_back(std::sqrt(std::max(0.0, cov(k, k))) / kRadPerDeg);
  }

  double before = 0, after = 0;
  int nb = 0, na = 0;
  for (size_t i = 0; i < shots.size(); ++i) {
    ShotResult sr;
    sr.name = shots[i].name;
    int sb = 0;
    sr.residual_before_px = line_residual(shots[i], seen[i], field, start, o, &sb);
    sr.residual_after_px = line_residual(shots[i], seen[i], field, res.calibration, o, &sr.samples);
    for (const auto& m : ms) sr.matched += m.shot == i ? 1 : 0;
    sr.line_points = static_cast<int>(seen[i].line_points.size());
    sr.border_points = static_cast<int>(seen[i].border_points.size());
    sr.seen = seen[i];
    before += sr.residual_before_px * sb;
    nb += sb;
    after += sr.residual_after_px * sr.samples;
    na += sr.samples;
    res.shots.push_back(sr);
  }
  res.residual_before_px = nb ? before / nb : o.truncate_px;
  res.residual_after_px = na ? after / na : o.truncate_px;
  if (res.residual_after_px > o.max_residual_px)
    throw std::runtime_error("the fit does not explain the images: residual " + num(res.residual_after_px) +
                             " px after the fit (" + num(res.residual_before_px) + " before, at most " +
                             num(o.max_residual_px) +
                             " accepted): is the robot's place on the field right, and the "
                             "pose?");
  return res;
}

}  // namespace naostack::calibrate
