#include "services/us_obstacles/us_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace naostack::us_obstacles {
namespace {

constexpr double kPi = 3.14159265358979323846;

double normalize(double a)
{
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Floor modulo: the storage index of world cell w on a torus of n cells.
inline int wrap(long w, int n)
{
  const long m = w % n;
  return static_cast<int>(m < 0 ? m + n : m);
}

}  // namespace

const char* pair_name(Pair p)
{
  switch (p) {
    case Pair::LeftToLeft:
      return "left_to_left";
    case Pair::RightToRight:
      return "right_to_right";
    case Pair::LeftToRight:
      return "left_to_right";
    case Pair::RightToLeft:
      return "right_to_left";
  }
  return "unknown";
}

const runtime::ParamTable<Cone>& cone_table()
{
  static const auto t =
      runtime::ParamTable<Cone>()
          .number("x_m", &Cone::x_m, runtime::in(-0.3, 0.3), "m", "cone origin, forward of the torso centre")
          .number("y_m", &Cone::y_m, runtime::in(-0.3, 0.3), "m", "cone origin, to the left")
          .number("angle_deg", &Cone::angle_rad, runtime::in(-180, 180), "deg", "axis angle, left positive", kPi / 180)
          .number("opening_deg", &Cone::opening_rad, runtime::Limits{0, 180, true, false}, "deg",
                  "full opening angle of the cone", kPi / 180);
  return t;
}

const runtime::ParamTable<Config>& config_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t = [] {
    runtime::ParamTable<Config> t;
    t.number("grid.cells", &Config::cells, in(4, 1024), "cells", "grid cells per side (§2.1: 80)")
        .number("grid.size_m", &Config::size_m, above(0), "m", "grid side length, robot in the centre (§2.1: 2.7)")
        .number("history", &Config::history, in(1, static_cast<double>(kMaxHistory)), "entries",
                "ring buffer of measurements per cell (§2.1: 16)")
        .number("occupied_threshold", &Config::occupied_threshold, at_least(1), "entries",
                "a cell is an obstacle when at least this many entries say occupied (§2.1: 10)")
        .number("max_distance_m", &Config::max_distance_m, above(0), "m",
                "distances capped here; longer ones are often the floor (§2.1: 1.2)")
        .number("min_distance_m", &Config::min_distance_m, at_least(0), "m",
                "at or below: a close measurement that only strengthens existing obstacles")
        .number("arc_thickness_m", &Config::arc_thickness_m, above(0), "m",
                "occupied arc at the measured distance (§2.1: 0.1)")
        .number("forget_period_s", &Config::forget_period_s, above(0), "s",
                "a free entry is added to every cell this often (§2.1: 2)")
        .flag("further_echoes_occupied", &Config::further_echoes_occupied,
              "later echoes occupy too (false: they only free the area up to themselves, §2.1)")
        .number("min_cluster_cells", &Config::min_cluster_cells, at_least(1), "cells",
                "smaller clusters are not reported")
        .number("arc_narrowing_slack", &Config::arc_narrowing_slack, in(-1, static_cast<double>(kMaxHistory)),
                "entries",
                "an echo's arc marks only cells within this many occupied entries of its best-supported cell; -1: "
                "the whole arc (§2.1)")
        .number("merge_distance_m", &Config::merge_distance_m, at_least(0), "m",
                "clusters whose centres are nearer than this are reported as one obstacle; 0: never merged")
        .number("centre_depth_m", &Config::centre_depth_m, at_least(0), "m",
                "reported centre this far behind the heard front (arc_thickness_m / 2: the plain weighted mean)");
    t.number("max_tilt_rad", &Config::max_tilt_rad, in(0, kPi), "rad",
             "torso tilt from vertical (LoLA Angles) above which nothing is entered (§2.1 assumes an upright torso)")
        .number("floor.sonar_height_m", &Config::floor_sonar_height_m, above(0), "m",
                "sonar above the floor with the torso upright (walking stand)")
        .number("floor.depression_deg", &Config::floor_depression_rad, in(0, 90), "deg",
                "below horizontal, upright: the direction the floor echoes from", kPi / 180)
        .number("floor.margin_m", &Config::floor_margin_m, at_least(0), "m",
                "echoes this much nearer than the expected floor (torso pitch and roll) count as floor")
        .number("arms.max_shoulder_pitch_rad", &Config::arm_max_shoulder_pitch_rad, in(-kPi, kPi), "rad",
                "an arm is in front of the sonar below this shoulder pitch ...")
        .number("arms.max_shoulder_roll_rad", &Config::arm_max_shoulder_roll_rad, in(0, kPi), "rad",
                "... and within this shoulder roll (not held out sideways)")
        .number("arms.echo_within_m", &Config::arm_echo_within_m, at_least(0), "m",
                "echoes nearer than this are the arm while one is in front: not entered");
    for (size_t i = 0; i < kPairs; ++i) {
      t.nested(
          std::string("cones.") + pair_name(static_cast<Pair>(i)) + ".", [i](Config& c) -> Cone& { return c.cones[i]; },
          cone_table());
    }
    t.rule("occupied_threshold", [](const Config& c) {
       return c.occupied_threshold <= c.history ? "" : "must not exceed history";
     }).rule("min_distance_m", [](const Config& c) {
      return c.min_distance_m < c.max_distance_m ? "" : "must be below max_distance_m";
    });
    return t;
  }();
  return t;
}

void Config::validate() const
{
  if (const std::string what = config_table().check(*this); !what.empty()) {
    throw std::invalid_argument("us_obstacles config: " + what);
  }
}

// ---------------------------------------------------------------------------------------------
UsGrid::UsGrid(const Config& config) : config_(config)
{
  config_.validate();
  n_ = config_.cells;
  cell_m_ = config_.size_m / n_;
  mask_ = static_cast<uint16_t>(config_.history == 16 ? 0xFFFFu : ((1u << config_.history) - 1u));
  cells_.assign(static_cast<size_t>(n_) * n_, Cell{});
  visited_.assign(cells_.size(), 0);
  stack_.reserve(cells_.size());
  row_.assign(static_cast<size_t>(n_), 0);
  col_.assign(static_cast<size_t>(n_), 0);
  update_tables();
}

void UsGrid::update_tables()
{
  for (int i = 0; i < n_; ++i) {
    row_[static_cast<size_t>(i)] = static_cast<size_t>(wrap(origin_y_ + i - n_ / 2, n_)) * n_;
    col_[static_cast<size_t>(i)] = static_cast<size_t>(wrap(origin_x_ + i - n_ / 2, n_));
  }
}

inline void UsGrid::push(Cell& c, bool occupied)
{
  // The cell is a ring buffer of the last `history` entries (§2.1); the oldest one drops out.
  const bool was = c.count >= config_.occupied_threshold;
  c.count = static_cast<uint8_t>(c.count - ((c.history >> (config_.history - 1)) & 1u));
  c.history = static_cast<uint16_t>(((c.history << 1) | (occupied ? 1u : 0u)) & mask_);
  c.count = static_cast<uint8_t>(c.count + (occupied ? 1 : 0));
  occupied_cells_ += static_cast<int>(c.count >= config_.occupied_threshold) - static_cast<int>(was);
}

void UsGrid::push(int gx, int gy, bool occupied)
{
  push(cells_[index(gx, gy)], occupied);
}

void UsGrid::clear()
{
  std::fill(cells_.begin(), cells_.end(), Cell{});
  occupied_cells_ = 0;
}

void UsGrid::forget()
{
  // §2.1: regular updates only touch cells inside a cone, so every 2 s every cell gets an empty
  // measurement: old obstacles fade, but stay long enough to walk around them.
  for (auto& c : cells_) push(c, false);
}

void UsGrid::clear_column(int wx)
{
  const int x = wrap(wx, n_);
  for (int y = 0; y < n_; ++y) {
    Cell& c = cells_[static_cast<size_t>(y) * n_ + x];
    occupied_cells_ -= c.count >= config_.occupied_threshold;
    c = Cell{};
  }
}

void UsGrid::clear_row(int wy)
{
  const int y = wrap(wy, n_);
  for (int x = 0; x < n_; ++x) {
    Cell& c = cells_[static_cast<size_t>(y) * n_ + x];
    occupied_cells_ -= c.count >= config_.occupied_threshold;
    c = Cell{};
  }
}

void UsGrid::move_to(const Pose2& odom)
{
  // §2.1: the robot stays in the centre; the grid is shifted in whole cells and never rotated.
  const long cx = std::lround(odom.x_m / cell_m_);
  const long cy = std::lround(odom.y_m / cell_m_);
  if (!placed_) {
    placed_ = true;
  } else {
    const long dx = cx - origin_x_;
    const long dy = cy - origin_y_;
    if (std::labs(dx) >= n_ || std::labs(dy) >= n_) {
      clear();
    } else {
      // World cells that enter the window are empty; the storage is a torus, nothing is copied.
      const long lo_x = origin_x_ - n_ / 2;
      for (long k = 0; k < std::labs(dx); ++k) clear_column(dx > 0 ? lo_x + n_ + k : cx - n_ / 2 + k);
      const long lo_y = origin_y_ - n_ / 2;
      for (long k = 0; k < std::labs(dy); ++k) clear_row(dy > 0 ? lo_y + n_ + k : cy - n_ / 2 + k);
    }
  }
  if (cx != origin_x_ || cy != origin_y_) {
    origin_x_ = cx;
    origin_y_ = cy;
    update_tables();
  }
  robot_ = {odom.x_m - static_cast<double>(cx) * cell_m_, odom.y_m - static_cast<double>(cy) * cell_m_, odom.theta_rad};
}

void UsGrid::cell_of(double x, double y, int& gx, int& gy) const
{
  const double c = std::cos(robot_.theta_rad), s = std::sin(robot_.theta_rad);
  gx = static_cast<int>(std::lround((robot_.x_m + c * x - s * y) / cell_m_));
  gy = static_cast<int>(std::lround((robot_.y_m + s * x + c * y) / cell_m_));
}

void UsGrid::cell_center(int gx, int gy, double& x, double& y) const
{
  const double c = std::cos(robot_.theta_rad), s = std::sin(robot_.theta_rad);
  const double dx = gx * cell_m_ - robot_.x_m, dy = gy * cell_m_ - robot_.y_m;
  x = c * dx + s * dy;
  y = -s * dx + c * dy;
}

const char* UsGrid::check(const Measurement& m) const
{
  if (static_cast<size_t>(m.pair) >= kPairs) return "unknown transmitter/receiver pair";
  if (!(m.range_m >= 0)) return "range is negative or not a number";
  if (m.echo_count > kMaxEchoes) return "more than 10 echoes";
  for (size_t i = 0; i < m.echo_count; ++i) {
    const float d = m.echoes_m[i];
    if (!std::isfinite(d)) return "echo distance is not finite";
    if (d <= 0) return "echo distance is not positive";
    if (i > 0 && d < m.echoes_m[i - 1]) return "echo distances are not ascending";
  }
  return nullptr;
}

void UsGrid::add(const Measurement& m)
{
  if (const char* why = check(m)) {
    throw std::invalid_argument(std::string("us_obstacles: ") + pair_name(m.pair) + " measurement: " + why);
  }
  // Distance intervals along the cone and what each does to its cells (§2.1).
  std::array<Segment, 2 * kMaxEchoes + 2> segs;
  size_t n = 0;
  const double max_d = m.range_m > 0 ? std::min<double>(m.range_m, config_.max_distance_m) : config_.max_distance_m;
  const double t = config_.arc_thickness_m;
  auto seg = [&](double r0, double r1, Action a) {
    if (r1 > r0) segs[n++] = {r0 * r0, r1 * r1, a};
  };
  double end = 0;  // where the last interval ended
  bool first = true;
  bool in_range_end = false;  // an echo at/after max: free up to max
  for (size_t i = 0; i < m.echo_count; ++i) {
    const double d = m.echoes_m[i];
    if (d >= max_d) {
      // Distances are capped at max (§2.1: longer ones may come from the floor): nothing (more)
      // within range, so the rest of the cone up to max is free.
      in_range_end = true;
      break;
    }
    if (first) {
      first = false;
      if (d <= config_.min_distance_m) {
        // Close measurement: below the sensor's minimum distance the echo cannot be placed, so
        // only obstacles already in the grid closer than d are confirmed (§2.1).
        seg(0, d, Action::Support);
      } else {
        seg(0, d, Action::Free);  // normal measurement: free up to the distance
      }
      seg(d, d + t, Action::Occupy);  // for both kinds: an occupied arc 100 mm thick (§2.1)
      end = d + t;
    } else {
      // A further echo: the area up to it is free again (§2.1, narrows down an obstacle seen by
      // an overlapping cone). Its own arc is occupied only when configured so.
      seg(end, d, Action::Free);
      if (config_.further_echoes_occupied) seg(std::max(d, end), d + t, Action::Occupy);
      end = std::max(end, d + t);
    }
  }
  if (first || in_range_end) seg(end, max_d, Action::Free);
  if (n == 0) return;
  const Cone& cone = config_.cones[static_cast<size_t>(m.pair)];
  int occupy_min = 0;
  if (config_.arc_narrowing_slack >= 0 && !first) {
    // The echo comes from somewhere on its arc. Where the arc already crosses cells that earlier
    // arcs (other cones, other robot positions) marked, the obstacle is there: only the arc's
    // best-supported cells are marked again, and its other cells are left alone, so that arcs
    // intersect down to the obstacle instead of piling up along the cone's whole width.
    occupy_min = apply_cone(cone, segs.data(), n, true, 0) - config_.arc_narrowing_slack;
  }
  apply_cone(cone, segs.data(), n, false, occupy_min);
}

int UsGrid::apply_cone(const Cone& cone, const Segment* segs, size_t n_segs, bool scan, int occupy_min)
{
  int max_count = 0;
  const double ct = std::cos(robot_.theta_rad), st = std::sin(robot_.theta_rad);
  const double sx = robot_.x_m + ct * cone.x_m - st * cone.y_m;
  const double sy = robot_.y_m + st * cone.x_m + ct * cone.y_m;
  const double phi = robot_.theta_rad + cone.angle_rad;
  const double half = cone.opening_rad / 2;
  const double ax = std::cos(phi), ay = std::sin(phi);
  const double cos_half = std::cos(half);
  const double cos2 = half >= kPi / 2 ? 0.0 : cos_half * cos_half;
  const double r_max_sq = segs[n_segs - 1].r1_sq;
  const double r_max = std::sqrt(r_max_sq);

  // Bounding box of the sector: its apex, both edge ends, and the circle's extreme points that
  // lie inside the opening.
  double min_x = sx, max_x = sx, min_y = sy, max_y = sy;
  auto include = [&](double a) {
    const double px = sx + r_max * std::cos(a), py = sy + r_max * std::sin(a);
    min_x = std::min(min_x, px);
    max_x = std::max(max_x, px);
    min_y = std::min(min_y, py);
    max_y = std::max(max_y, py);
  };
  include(phi - half);
  include(phi + half);
  for (int k = 0; k < 4; ++k) {
    const double a = k * kPi / 2;
    if (std::fabs(normalize(a - phi)) <= half) include(a);
  }
  const int lo = -n_ / 2, hi = n_ - n_ / 2 - 1;
  const int gx0 = std::max(lo, static_cast<int>(std::ceil(min_x / cell_m_)));
  const int gx1 = std::min(hi, static_cast<int>(std::floor(max_x / cell_m_)));
  const int gy0 = std::max(lo, static_cast<int>(std::ceil(min_y / cell_m_)));
  const int gy1 = std::min(hi, static_cast<int>(std::floor(max_y / cell_m_)));
  if (gx0 > gx1 || gy0 > gy1) return 0;

  const int thr = config_.occupied_threshold;
  for (int gy = gy0; gy <= gy1; ++gy) {
    Cell* row = cells_.data() + row_[static_cast<size_t>(gy + n_ / 2)];
    const double vy = gy * cell_m_ - sy;
    if (vy * vy >= r_max_sq) continue;
    // Only the row's chord of the circle can be inside the cone.
    const double w = std::sqrt(r_max_sq - vy * vy);
    const int x0 = std::max(gx0, static_cast<int>(std::ceil((sx - w) / cell_m_)));
    const int x1 = std::min(gx1, static_cast<int>(std::floor((sx + w) / cell_m_)));
    const size_t* col = col_.data() + (n_ / 2);
    for (int gx = x0; gx <= x1; ++gx) {
      const double vx = gx * cell_m_ - sx;
      const double d2 = vx * vx + vy * vy;
      if (d2 >= r_max_sq) continue;
      const double dot = vx * ax + vy * ay;
      if (dot < 0 || dot * dot < d2 * cos2) continue;  // outside the opening
      for (size_t s = 0; s < n_segs; ++s) {
        if (d2 < segs[s].r1_sq) {
          if (d2 >= segs[s].r0_sq) {
            Cell& c = row[col[gx]];
            if (scan) {
              if (segs[s].action == Action::Occupy) max_count = std::max<int>(max_count, c.count);
              break;
            }
            switch (segs[s].action) {
              case Action::Free:
                push(c, false);
                break;
              case Action::Occupy:
                if (c.count >= occupy_min) push(c, true);
                break;
              case Action::Support:
                if (c.count >= thr) push(c, true);  // counts as measured occupied again
                break;
            }
          }
          break;
        }
      }
    }
  }
  return max_count;
}

std::span<const Obstacle> UsGrid::cluster()
{
  n_obstacles_ = 0;
  dropped_ = 0;
  if (occupied_cells_ == 0) return {};
  std::fill(visited_.begin(), visited_.end(), 0);
  const int half = n_ / 2;
  const int thr = config_.occupied_threshold;
  const double ct = std::cos(robot_.theta_rad), st = std::sin(robot_.theta_rad);
  auto occupied_at = [&](int gx, int gy) { return cells_[index(gx, gy)].count >= thr; };

  for (int sy = -half; sy < n_ - half; ++sy) {
    for (int sx = -half; sx < n_ - half; ++sx) {
      const int start = (sy + half) * n_ + (sx + half);
      if (visited_[start] || !occupied_at(sx, sy)) continue;
      visited_[start] = 1;
      stack_.clear();
      stack_.push_back(start);
      // Weighted mean in polar coordinates around the robot (B-Human 2013): an arc-shaped
      // cluster then keeps its distance instead of being pulled towards the robot.
      double w_sum = 0, d_sum = 0, d2_sum = 0, a_sum = 0, a2_sum = 0;
      double a_min = 0, a_max = 0;
      int count = 0;
      while (!stack_.empty()) {
        const int i = stack_.back();
        stack_.pop_back();
        const int gx = i % n_ - half, gy = i / n_ - half;
        const double w = cells_[index(gx, gy)].count;
        const double dx = gx * cell_m_ - robot_.x_m, dy = gy * cell_m_ - robot_.y_m;
        const double px = ct * dx + st * dy, py = -st * dx + ct * dy;
        const double d = std::sqrt(px * px + py * py);
        double a = std::atan2(py, px);
        if (count == 0) {
          a_min = a_max = a;
        } else {
          const double centre = (a_min + a_max) / 2;  // keep clusters behind the robot connected
          a = centre + normalize(a - centre);
          a_min = std::min(a_min, a);
          a_max = std::max(a_max, a);
        }
        w_sum += w;
        d_sum += w * d;
        d2_sum += w * d * d;
        a_sum += w * a;
        a2_sum += w * a * a;
        ++count;
        for (int ny = std::max(gy - 1, -half); ny <= std::min(gy + 1, n_ - half - 1); ++ny) {
          for (int nx = std::max(gx - 1, -half); nx <= std::min(gx + 1, n_ - half - 1); ++nx) {
            const int j = (ny + half) * n_ + (nx + half);
            if (!visited_[j] && occupied_at(nx, ny)) {
              visited_[j] = 1;
              stack_.push_back(j);
            }
          }
        }
      }
      if (count < config_.min_cluster_cells) continue;
      if (n_obstacles_ == kMaxObstacles) {
        ++dropped_;
        continue;
      }
      const double d_mean = d_sum / w_sum, a_mean = a_sum / w_sum;
      const double d_centre = std::max(0.0, d_mean + config_.centre_depth_m - config_.arc_thickness_m / 2);
      // Spread along and across the direction, plus a cell's own extent (a single cell is not a
      // point), rotated into the robot frame.
      const double cell_var = cell_m_ * cell_m_ / 12.0;
      // An arc bends away from its mean's tangent: a point da off the mean direction lies
      // d (1 - cos da) ~ d da^2 / 2 nearer, which a Gaussian along the tangent does not cover.
      // Its variance (d^2 var_a^2 / 2 for a Gaussian da) is added along the direction, so that a
      // wide arc's covariance covers its ends (a single cone's echo: the obstacle is anywhere on it).
      const double var_a = std::max(0.0, a2_sum / w_sum - a_mean * a_mean);
      const double var_r =
          std::max(0.0, d2_sum / w_sum - d_mean * d_mean) + cell_var + d_mean * d_mean * var_a * var_a / 2;
      const double var_t = var_a * d_mean * d_mean + cell_var;
      const double c = std::cos(a_mean), s = std::sin(a_mean);
      Obstacle& o = obstacles_[n_obstacles_++];
      o.x_m = d_centre * c;
      o.y_m = d_centre * s;
      o.cov_xx = c * c * var_r + s * s * var_t;
      o.cov_yy = s * s * var_r + c * c * var_t;
      o.cov_xy = c * s * (var_r - var_t);
      o.cells = count;
      o.weight = static_cast<int>(w_sum);
    }
  }
  merge_near();
  return {obstacles_.data(), n_obstacles_};
}

void UsGrid::merge_near()
{
  // One obstacle's cells can fall apart into neighbouring clusters (an arc partly freed by the
  // other cone, a dropout); clusters whose centres are nearer than a robot's size are one
  // obstacle: their weighted mean, with the spread of both (mixture moments).
  const double m2 = config_.merge_distance_m * config_.merge_distance_m;
  if (m2 <= 0) return;
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < n_obstacles_ && !merged; ++i) {
      for (size_t j = i + 1; j < n_obstacles_ && !merged; ++j) {
        Obstacle& a = obstacles_[i];
        const Obstacle& b = obstacles_[j];
        const double dx = a.x_m - b.x_m, dy = a.y_m - b.y_m;
        if (dx * dx + dy * dy >= m2) continue;
        const double wa = a.weight, wb = b.weight, w = std::max(1.0, wa + wb);
        const double x = (wa * a.x_m + wb * b.x_m) / w, y = (wa * a.y_m + wb * b.y_m) / w;
        auto moment = [&](double ca, double cb, double pa, double qa, double pb, double qb, double p, double q) {
          return (wa * (ca + (pa - p) * (qa - q)) + wb * (cb + (pb - p) * (qb - q))) / w;
        };
        a.cov_xx = moment(a.cov_xx, b.cov_xx, a.x_m, a.x_m, b.x_m, b.x_m, x, x);
        a.cov_yy = moment(a.cov_yy, b.cov_yy, a.y_m, a.y_m, b.y_m, b.y_m, y, y);
        a.cov_xy = moment(a.cov_xy, b.cov_xy, a.x_m, a.y_m, b.x_m, b.y_m, x, y);
        a.x_m = x;
        a.y_m = y;
        a.cells += b.cells;
        a.weight += b.weight;
        obstacles_[j] = obstacles_[--n_obstacles_];
        merged = true;
      }
    }
  }
}

void UsGrid::snapshot(uint8_t* out, size_t size) const
{
  const size_t need = static_cast<size_t>(n_) * n_;
  if (size < need) throw std::invalid_argument("us_obstacles: snapshot buffer smaller than cells^2");
  const int half = n_ / 2;
  for (int gy = -half; gy < n_ - half; ++gy) {
    for (int gx = -half; gx < n_ - half; ++gx) {
      out[static_cast<size_t>(gy + half) * n_ + (gx + half)] = cells_[index(gx, gy)].count;
    }
  }
}

// ---------------------------------------------------------------------------------------------
double torso_tilt_rad(double angle_x_rad, double angle_y_rad)
{
  // The torso's z axis against gravity: cos(tilt) = cos(roll) cos(pitch) for LoLA's angles.
  return std::acos(std::clamp(std::cos(angle_x_rad) * std::cos(angle_y_rad), -1.0, 1.0));
}

double expected_floor_m(const Config& c, double cone_angle_rad, const Posture& p)
{
  // The upright floor direction (depression below the cone's axis), turned by the torso's
  // pitch and roll (LoLA: rot_y(pitch) * rot_x(roll)); where it meets the floor from the sonar's
  // height is the floor echo's slant distance.
  const double cd = std::cos(c.floor_depression_rad), sd = std::sin(c.floor_depression_rad);
  const double a = std::cos(cone_angle_rad) * cd, b = std::sin(cone_angle_rad) * cd, z = -sd;
  const double r = std::isfinite(p.angle_x_rad) ? p.angle_x_rad : 0.0;
  const double q = std::isfinite(p.angle_y_rad) ? p.angle_y_rad : 0.0;
  const double ez = -a * std::sin(q) + (b * std::sin(r) + z * std::cos(r)) * std::cos(q);
  if (ez > -1e-3) return std::numeric_limits<double>::infinity();
  return c.floor_sonar_height_m / -ez;
}

bool arm_in_front(const Config& c, const Posture& p, int side)
{
  const size_t i = side == 0 ? 0 : 1;
  return p.shoulder_pitch_rad[i] < c.arm_max_shoulder_pitch_rad &&
         std::abs(p.shoulder_roll_rad[i]) <= c.arm_max_shoulder_roll_rad;
}

bool UsObstacleModel::gate(const Measurement& in, Measurement& out)
{
  const Config& c = grid_.config();
  out = in;
  if (in.echo_count > 0 && in.echoes_m[0] < c.arm_echo_within_m &&
      (arm_in_front(c, posture_, 0) || arm_in_front(c, posture_, 1))) {
    // The first echo is (probably) the own arm; whatever is behind it is hidden.
    ++arm_;
    return false;
  }
  const double floor =
      expected_floor_m(c, c.cones[static_cast<size_t>(in.pair)].angle_rad, posture_) - c.floor_margin_m;
  if (floor < c.max_distance_m) {
    // Echoes from the expected floor on are the floor: the measurement covers the cone up to there.
    size_t n = 0;
    while (n < in.echo_count && in.echoes_m[n] < floor) ++n;
    if (n < in.echo_count && in.echoes_m[n] < floor + 2 * c.floor_margin_m) ++floor_;  // not a no-echo value
    out.echo_count = static_cast<uint8_t>(n);
    out.range_m = static_cast<float>(std::max(floor, 1e-3));
    if (in.range_m > 0) out.range_m = std::min(out.range_m, in.range_m);
  }
  return true;
}

UsObstacleModel::UsObstacleModel(const Config& config) : grid_(config)
{}

void UsObstacleModel::set_odometry(const Pose2& odom)
{
  grid_.move_to(odom);
}

void UsObstacleModel::set_penalized(bool penalized)
{
  if (penalized && !penalized_) {
    grid_.clear();
    n_obstacles_ = 0;
  }
  penalized_ = penalized;
}

std::span<const Obstacle> UsObstacleModel::update(uint64_t stamp_ns, std::span<const Measurement> measurements,
                                                  std::string* errors)
{
  if (penalized_) {
    // §2.1: cleared while penalized; nothing measured then is entered (the robot is carried).
    n_obstacles_ = 0;
    return {};
  }
  const auto period_ns = static_cast<uint64_t>(grid_.config().forget_period_s * 1e9);
  if (!started_ || stamp_ns < last_forget_ns_) {
    started_ = true;
    last_forget_ns_ = stamp_ns;
  } else if (stamp_ns - last_forget_ns_ >= period_ns) {
    grid_.forget();
    ++forgets_;
    last_forget_ns_ += period_ns * ((stamp_ns - last_forget_ns_) / period_ns);
  }
  const double tilt = torso_tilt_rad(posture_.angle_x_rad, posture_.angle_y_rad);
  const bool tilted = std::isfinite(tilt) && tilt > grid_.config().max_tilt_rad;
  for (const auto& m : measurements) {
    if (tilted) {
      // Fallen or strongly tilted: the cones see the floor or the sky, not obstacles (§2.1 is 2-D).
      ++tilted_;
      continue;
    }
    if (const char* why = grid_.check(m)) {
      ++invalid_;
      if (errors) {
        *errors += pair_name(m.pair);
        *errors += ": ";
        *errors += why;
        *errors += '\n';
      }
      continue;
    }
    Measurement gated;
    if (gate(m, gated)) grid_.add(gated);
  }
  const auto obs = grid_.cluster();
  n_obstacles_ = obs.size();
  std::copy(obs.begin(), obs.end(), obstacles_.begin());
  return {obstacles_.data(), n_obstacles_};
}

}  // namespace naostack::us_obstacles
