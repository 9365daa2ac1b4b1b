#include "services/obstacle_model/obstacle_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace naostack::obstacle_model {

namespace {

double seconds(uint64_t a, uint64_t b)
{
  return a > b ? (a - b) * 1e-9 : 0.0;
}

int source_index(uint8_t bit)
{
  switch (bit) {
    case Source::sonar:
      return 0;
    case Source::vision:
      return 1;
    case Source::bumper:
      return 2;
    case Source::arm:
      return 3;
    default:
      return -1;
  }
}

Eigen::Matrix2d diag(double sx, double sy)
{
  return Eigen::Vector2d(sx * sx, sy * sy).asDiagonal();
}

}  // namespace

const runtime::ParamTable<Params>& params_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<Params>()
          .number("tracking.association_distance_m", &Params::association_distance_m, above(0), "m",
                  "a measurement joins the nearest track this close (about a robot's size)")
          .number("tracking.merge_distance_m", &Params::merge_distance_m, at_least(0), "m",
                  "tracks closer than this become one (a robot is 0.4 m wide)")
          .number("tracking.forget_after_s", &Params::forget_after_s, above(0), "s",
                  "a track unseen this long is forgotten (as the sonar grid forgets, §2.1: 2 s)")
          .number("tracking.max_position_sigma_m", &Params::max_position_sigma_m, above(0), "m",
                  "a track more uncertain than this is forgotten")
          .number("tracking.accel_noise_mps2", &Params::accel_noise_mps2, at_least(0), "m/s^2",
                  "constant-velocity model: random acceleration (1 sigma)")
          .number("tracking.initial_velocity_sigma_mps", &Params::initial_velocity_sigma_mps, above(0), "m/s",
                  "velocity uncertainty of a new track (NAOs walk at most about 0.3-0.5 m/s)")
          .number("velocity.min_updates", &Params::velocity_min_updates, at_least(2), "updates",
                  "velocity reported (\"if known\", §2) after this many updates ...")
          .number("velocity.min_span_s", &Params::velocity_min_span_s, at_least(0), "s",
                  "... over at least this long ...")
          .number("velocity.max_sigma_mps", &Params::velocity_max_sigma_mps, above(0), "m/s",
                  "... and once it is this certain")
          .number("vision.distance_sigma_ratio", &Params::vision_distance_sigma_ratio, at_least(0), "",
                  "foot-point distance error as a share of the distance")
          .number("vision.min_sigma_m", &Params::vision_min_sigma_m, above(0), "m",
                  "foot-point distance error at least")
          .number("vision.bearing_sigma_rad", &Params::vision_bearing_sigma_rad, at_least(0), "rad",
                  "foot-point bearing error (much better than distance in an image)")
          .number("sonar.min_sigma_m", &Params::sonar_min_sigma_m, above(0), "m",
                  "added to the cluster covariance of nao/us_obstacles (cell size, echo arc)")
          .number("bumper.threshold", &Params::bumper_threshold, in(0, 1), "",
                  "LoLA touch value that counts as pressed (bumpers are 0 or 1)")
          .number("bumper.min_frames", &Params::bumper_min_frames, at_least(1), "frames",
                  "pressed in this many consecutive frames (debounce)")
          .number("bumper.x_m", &Params::bumper_x_m, in(-1, 1), "m",
                  "obstacle of a pressed bumper: just ahead of the toes (ankle at x 0) ...")
          .number("bumper.y_m", &Params::bumper_y_m, in(-1, 1), "m", "... of the left (+y) or right (-y) foot")
          .number("bumper.sigma_m", &Params::bumper_sigma_m, above(0), "m", "position error of a bumper obstacle")
          .number("arm.delay_s", &Params::arm_delay_s, at_least(0), "s",
                  "joints follow a command this much later: compare with the command this old")
          .number("arm.window_frames", &Params::arm_window_frames, in(1, 64), "frames",
                  "mean shoulder pitch error over this many frames")
          .number("arm.error_threshold_rad", &Params::arm_error_threshold_rad, above(0), "rad",
                  "a mean error above this is an arm in contact (more than walking arm swing deviates)")
          .number("arm.min_stiffness", &Params::arm_min_stiffness, in(0, 1), "",
                  "below this stiffness an arm is limp: never in contact")
          .number("arm.command_timeout_s", &Params::arm_command_timeout_s, at_least(0), "s",
                  "no nao/joint_command for this long: no arm contact")
          .number("arm.x_m", &Params::arm_x_m, in(-1, 1), "m",
                  "obstacle of an arm in contact: ahead (arm pushed back) or behind (pushed forward) ...")
          .number("arm.y_m", &Params::arm_y_m, in(-1, 1), "m", "... beside the left (+y) or right (-y) shoulder")
          .number("arm.sigma_m", &Params::arm_sigma_m, above(0), "m", "position error of an arm obstacle");
  return t;
}

void validate(const Params& p)
{
  if (const std::string what = params_table().check(p); !what.empty()) {
    throw std::invalid_argument("obstacle_model parameter " + what);
  }
}

bool Track::velocity_valid(const Params& p) const
{
  if (updates < p.velocity_min_updates) return false;
  if (seconds(last_seen_ns, first_seen_ns) < p.velocity_min_span_s) return false;
  const double s2 = std::max(P(2, 2), P(3, 3));
  return s2 <= p.velocity_max_sigma_mps * p.velocity_max_sigma_mps;
}

uint8_t Track::sources(uint64_t now_ns, const Params& p) const
{
  uint8_t bits = 0;
  for (int i = 0; i < 4; ++i) {
    const uint64_t seen = source_seen_ns[static_cast<size_t>(i)];
    if (seen != 0 && seconds(now_ns, seen) <= p.forget_after_s) bits |= static_cast<uint8_t>(1u << i);
  }
  return bits;
}

Measurement vision_measurement(const Eigen::Vector2d& foot, const Params& p)
{
  // The foot-point distance error grows with distance (the image row's ground footprint), the
  // bearing error is small: an ellipse along the line of sight.
  Measurement m;
  m.position = foot;
  m.source = Source::vision;
  const double d = foot.norm();
  const double radial = std::max(p.vision_min_sigma_m, p.vision_distance_sigma_ratio * d);
  const double tangential = std::max(p.vision_min_sigma_m, p.vision_bearing_sigma_rad * d);
  const double a = std::atan2(foot.y(), foot.x());
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  m.covariance = r * diag(radial, tangential) * r.transpose();
  return m;
}

Measurement sonar_measurement(const Eigen::Vector2d& center, const Eigen::Matrix2d& covariance, const Params& p)
{
  Measurement m;
  m.position = center;
  m.source = Source::sonar;
  m.covariance = covariance + diag(p.sonar_min_sigma_m, p.sonar_min_sigma_m);
  return m;
}

int BumperContact::update(float l_left, float l_right, float r_left, float r_right, std::array<Measurement, 2>& out)
{
  const bool pressed[2] = {std::max(l_left, l_right) >= p_.bumper_threshold,
                           std::max(r_left, r_right) >= p_.bumper_threshold};
  int n = 0;
  for (int side = 0; side < 2; ++side) {
    int& f = frames_[static_cast<size_t>(side)];
    f = pressed[side] ? f + 1 : 0;
    if (f < p_.bumper_min_frames) continue;
    Measurement& m = out[static_cast<size_t>(n++)];
    m.position = {p_.bumper_x_m, side == 0 ? p_.bumper_y_m : -p_.bumper_y_m};
    m.covariance = diag(p_.bumper_sigma_m, p_.bumper_sigma_m);
    m.source = Source::bumper;
  }
  return n;
}

ArmContact::ArmContact(const Params& p) : p_(p)
{}

void ArmContact::command(uint64_t t_ns, double l_pitch, double r_pitch, double l_stiffness, double r_stiffness)
{
  Cmd& c = cmds_[cmd_next_];
  c.t_ns = t_ns;
  c.pitch[0] = l_pitch;
  c.pitch[1] = r_pitch;
  c.stiffness[0] = l_stiffness;
  c.stiffness[1] = r_stiffness;
  cmd_next_ = (cmd_next_ + 1) % cmds_.size();
  cmd_count_ = std::min(cmd_count_ + 1, cmds_.size());
}

const ArmContact::Cmd* ArmContact::command_at(uint64_t t_ns) const
{
  // The newest command not newer than t_ns (the one the joints have had time to follow).
  const Cmd* best = nullptr;
  for (size_t i = 0; i < cmd_count_; ++i) {
    const Cmd& c = cmds_[i];
    if (c.t_ns <= t_ns && (!best || c.t_ns > best->t_ns)) best = &c;
  }
  return best;
}

int ArmContact::update(uint64_t t_ns, double l_pitch, double r_pitch, std::array<Measurement, 2>& out)
{
  const uint64_t delay = static_cast<uint64_t>(p_.arm_delay_s * 1e9);
  const Cmd* c = t_ns > delay ? command_at(t_ns - delay) : nullptr;
  const uint64_t newest = cmd_count_ ? cmds_[(cmd_next_ + cmds_.size() - 1) % cmds_.size()].t_ns : 0;
  const bool fresh = c && seconds(t_ns, newest) <= p_.arm_command_timeout_s;
  const double measured[2] = {l_pitch, r_pitch};
  const size_t w = static_cast<size_t>(p_.arm_window_frames);
  int n = 0;
  for (size_t side = 0; side < 2; ++side) {
    if (!fresh || c->stiffness[side] < p_.arm_min_stiffness) {
      err_count_[side] = 0;  // no command or a limp arm: no contact, start over
      err_next_[side] = 0;
      mean_[side] = 0;
      continue;
    }
    err_[side][err_next_[side]] = measured[side] - c->pitch[side];
    err_next_[side] = (err_next_[side] + 1) % w;
    err_count_[side] = std::min(err_count_[side] + 1, static_cast<int>(w));
    double sum = 0;
    for (size_t i = 0; i < static_cast<size_t>(err_count_[side]); ++i) sum += err_[side][i];
    mean_[side] = sum / err_count_[side];
    if (err_count_[side] < static_cast<int>(w) || std::abs(mean_[side]) < p_.arm_error_threshold_rad) continue;
    // Shoulder pitch grows as the arm swings back: measured > commanded means it was pushed back
    // by something in front; measured < commanded, by something behind.
    Measurement& m = out[static_cast<size_t>(n++)];
    m.position = {mean_[side] > 0 ? p_.arm_x_m : -p_.arm_x_m, side == 0 ? p_.arm_y_m : -p_.arm_y_m};
    m.covariance = diag(p_.arm_sigma_m, p_.arm_sigma_m);
    m.source = Source::arm;
  }
  return n;
}

ObstacleModel::ObstacleModel(const Params& p) : p_(p)
{
  validate(p_);
  tracks_.reserve(max_tracks + 1);
}

void ObstacleModel::odometry(const geometry::Pose2& pose)
{
  if (!have_odometry_) {
    last_odometry_ = pose;
    have_odometry_ = true;
    return;
  }
  // Robot motion since the last pose, in the last robot frame; points move the opposite way.
  const geometry::Pose2 delta = last_odometry_.inverse() * pose;
  last_odometry_ = pose;
  const double c = std::cos(delta.theta), s = std::sin(delta.theta);
  Eigen::Matrix2d rt;  // R(-theta)
  rt << c, s, -s, c;
  Eigen::Matrix4d j = Eigen::Matrix4d::Zero();
  j.topLeftCorner<2, 2>() = rt;
  j.bottomRightCorner<2, 2>() = rt;
  for (Track& t : tracks_) {
    const Eigen::Vector2d p = rt * (t.position() - Eigen::Vector2d(delta.x, delta.y));
    const Eigen::Vector2d v = rt * t.velocity();
    t.x << p, v;
    t.P = j * t.P * j.transpose();
  }
}

void ObstacleModel::predict(Track& t, uint64_t t_ns) const
{
  if (t_ns <= t.t_ns) return;
  const double dt = seconds(t_ns, t.t_ns);
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f(0, 2) = f(1, 3) = dt;
  const double q = p_.accel_noise_mps2 * p_.accel_noise_mps2;
  Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
  const double a = dt * dt * dt * dt / 4, b = dt * dt * dt / 2, c = dt * dt;
  qm(0, 0) = qm(1, 1) = a * q;
  qm(0, 2) = qm(2, 0) = qm(1, 3) = qm(3, 1) = b * q;
  qm(2, 2) = qm(3, 3) = c * q;
  t.x = f * t.x;
  t.P = f * t.P * f.transpose() + qm;
  t.t_ns = t_ns;
}

void ObstacleModel::correct(Track& t, uint64_t t_ns, const Measurement& m)
{
  predict(t, t_ns);
  const Eigen::Matrix2d s = t.P.topLeftCorner<2, 2>() + m.covariance;
  const Eigen::Matrix<double, 4, 2> k = t.P.leftCols<2>() * s.inverse();
  t.x += k * (m.position - t.position());
  t.P = (Eigen::Matrix4d::Identity() - k * Eigen::Matrix<double, 2, 4>::Identity()) * t.P;
  t.P = 0.5 * (t.P + t.P.transpose());
  t.last_seen_ns = std::max(t.last_seen_ns, t_ns);
  ++t.updates;
  const int si = source_index(m.source);
  if (si >= 0) t.source_seen_ns[static_cast<size_t>(si)] = std::max(t.source_seen_ns[static_cast<size_t>(si)], t_ns);
}

int ObstacleModel::nearest(const Eigen::Vector2d& z, uint64_t used_mask) const
{
  int best = -1;
  double best_d = p_.association_distance_m;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (i < 64 && (used_mask >> i) & 1u) continue;
    const double d = (tracks_[i].position() - z).norm();
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int ObstacleModel::start_track(uint64_t t_ns, const Measurement& m)
{
  if (tracks_.size() >= max_tracks) {
    // Full: the track seen longest ago makes room.
    auto oldest = std::min_element(tracks_.begin(), tracks_.end(),
                                   [](const Track& a, const Track& b) { return a.last_seen_ns < b.last_seen_ns; });
    if (oldest->last_seen_ns > t_ns) return -1;
    tracks_.erase(oldest);
  }
  Track t;
  t.id = next_id_++;
  t.x << m.position, 0, 0;
  t.P.setZero();
  t.P.topLeftCorner<2, 2>() = m.covariance;
  t.P(2, 2) = t.P(3, 3) = p_.initial_velocity_sigma_mps * p_.initial_velocity_sigma_mps;
  t.t_ns = t.first_seen_ns = t.last_seen_ns = t_ns;
  t.updates = 1;
  const int si = source_index(m.source);
  if (si >= 0) t.source_seen_ns[static_cast<size_t>(si)] = t_ns;
  tracks_.push_back(t);
  return static_cast<int>(tracks_.size() - 1);
}

void ObstacleModel::add(uint64_t t_ns, const Measurement& m)
{
  latest_ns_ = std::max(latest_ns_, t_ns);
  const int i = nearest(m.position, 0);
  if (i >= 0) {
    correct(tracks_[static_cast<size_t>(i)], t_ns, m);
  } else {
    start_track(t_ns, m);
  }
}

void ObstacleModel::add_all(uint64_t t_ns, std::span<const Measurement> ms)
{
  latest_ns_ = std::max(latest_ns_, t_ns);
  uint64_t used = 0;
  for (const Measurement& m : ms) {
    const int i = nearest(m.position, used);
    int j = i;
    if (i >= 0) {
      correct(tracks_[static_cast<size_t>(i)], t_ns, m);
    } else {
      j = start_track(t_ns, m);
      if (j < 0) continue;
    }
    if (j < 64) used |= 1ull << j;
  }
}

void ObstacleModel::update(uint64_t t_ns)
{
  latest_ns_ = std::max(latest_ns_, t_ns);
  for (Track& t : tracks_) predict(t, latest_ns_);
  // Merge: tracks that came close describe one obstacle (e.g. sonar and vision of one robot).
  for (size_t i = 0; i < tracks_.size(); ++i) {
    for (size_t j = i + 1; j < tracks_.size();) {
      Track& a = tracks_[i];
      const Track& b = tracks_[j];
      if ((a.position() - b.position()).norm() > p_.merge_distance_m) {
        ++j;
        continue;
      }
      const Eigen::Matrix4d ia = a.P.inverse(), ib = b.P.inverse();
      const Eigen::Matrix4d pf = (ia + ib).inverse();
      a.x = pf * (ia * a.x + ib * b.x);
      a.P = 0.5 * (pf + pf.transpose());
      a.id = std::min(a.id, b.id);
      a.first_seen_ns = std::min(a.first_seen_ns, b.first_seen_ns);
      a.last_seen_ns = std::max(a.last_seen_ns, b.last_seen_ns);
      a.updates += b.updates;
      for (size_t k = 0; k < 4; ++k) a.source_seen_ns[k] = std::max(a.source_seen_ns[k], b.source_seen_ns[k]);
      tracks_.erase(tracks_.begin() + static_cast<ptrdiff_t>(j));
    }
  }
  // Forget: unseen for too long, or too uncertain to be useful.
  const double max_var = p_.max_position_sigma_m * p_.max_position_sigma_m;
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 return seconds(latest_ns_, t.last_seen_ns) > p_.forget_after_s ||
                                        std::max(t.P(0, 0), t.P(1, 1)) > max_var;
                               }),
                tracks_.end());
}

}  // namespace naostack::obstacle_model
