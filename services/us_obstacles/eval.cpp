#include "services/us_obstacles/eval.hpp"

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace naostack::us_obstacles {
namespace {

// Distance from a cone's apex (axis +x, half opening `half`) to the nearest point of a disc at
// c with radius r that lies inside the cone, or -1: which obstacle a cone hears.
double cone_reach(const Eigen::Vector2d& c, double r, double half)
{
  const double dc = c.norm();
  if (dc <= r) return 0.0;
  double best = -1;
  if (std::abs(std::atan2(c.y(), c.x())) <= half) best = dc - r;
  for (double sgn : {-1.0, 1.0}) {  // the disc may reach into the cone across an edge
    const Eigen::Vector2d e(std::cos(sgn * half), std::sin(sgn * half));
    const double along = c.dot(e);
    if (along <= 0) continue;
    const double perp2 = (c - along * e).squaredNorm();
    if (perp2 > r * r) continue;
    const double d = along - std::sqrt(r * r - perp2);
    if (best < 0 || d < best) best = d;
  }
  return best;
}

struct Truth {
  uint32_t id;
  std::string kind;
  double radius;
  Eigen::Vector2d world;
};

double percentile(std::vector<double> v, double p)
{
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(idx));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

struct Track {
  double first_heard = -1;
  double detected_at = -1;
  int heard_updates = 0;
  int heard_after_detection = 0;
  int matched_heard = 0;
  std::vector<double> errors;
  bool heard_last = false;
  double unheard_since = -1;  // matched when it stopped being heard
  double kept_max = 0;
  bool kept_at_end = false;
};

std::string num(double v)
{
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string escape(const std::string& s)
{
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

EvalResult evaluate(const sim::Scenario& scenario, const Config& config, const EvalOptions& options)
{
  const sim::World world(scenario);
  if (options.frames_per_measurement < 1) {
    throw std::invalid_argument("us eval: frames_per_measurement not set (us_obstacles' sonar.frames_per_measurement)");
  }
  if (const auto what = sim::sonar_table().check(options.sonar); !what.empty()) {
    throw std::invalid_argument("us eval: sonar (config/sim.yaml sonar.*): " + what);
  }
  const sim::SonarConfig& sonar_cfg = options.sonar;  // the sim's cones and sensor limits
  UsObstacleModel model(config);
  const double duration = options.duration_s >= 0 ? options.duration_s : scenario.duration_s;
  const double period = options.frames_per_measurement * 0.012;

  // Ground truth: the other robots (moving) and every field's goal posts (static).
  std::vector<Truth> truths;
  for (const auto& r : scenario.robots) truths.push_back({r.id, "robot", sim::World::kRobotRadius, {0, 0}});
  uint32_t post_id = 1000;
  for (const auto& f : world.fields()) {
    const auto& d = f.dims;
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0})
        truths.push_back({post_id++, "post", d.goal_post_diameter / 2,
                          f.pose.to_field({sx * (d.length / 2 + d.goal_post_diameter / 2),
                                           sy * (d.goal_width / 2 + d.goal_post_diameter / 2)})});
  }
  std::vector<Track> tracks(truths.size());

  sim::WorldState state;
  std::vector<Eigen::Vector2d> rel(truths.size());
  std::vector<char> heard(truths.size());
  std::vector<int> match_of_truth(truths.size());
  std::vector<Eigen::Vector2d> prev_false, cur_false;
  std::vector<double> reported_counts, all_errors;
  long false_events = 0, false_total = 0;
  int updates = 0;

  for (uint64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * period;
    if (t > duration + 1e-9) break;
    world.at(t, state);
    for (size_t i = 0; i < truths.size(); ++i) {
      if (truths[i].kind == "robot") {
        for (const auto& o : state.obstacles) {
          if (o.id == truths[i].id) truths[i].world = {o.pose.x, o.pose.y};
        }
      }
      rel[i] = state.robot.to_robot(truths[i].world);
    }
    // Which obstacle each cone hears (the nearest inside it, within the model's range).
    std::fill(heard.begin(), heard.end(), 0);
    for (const auto* cone : {&sonar_cfg.left, &sonar_cfg.right}) {
      const sim::Pose2 sensor = state.robot * sim::Pose2{cone->x_m, cone->y_m, cone->heading_rad};
      double best = -1;
      size_t best_i = 0;
      for (size_t i = 0; i < truths.size(); ++i) {
        const double d = cone_reach(sensor.to_robot(truths[i].world), truths[i].radius, cone->opening_rad / 2);
        if (d >= 0 && (best < 0 || d < best)) best = d, best_i = i;
      }
      if (best >= 0 && best < config.max_distance_m) heard[best_i] = 1;
    }

    const auto sonar = world.sonar(state, k * static_cast<uint64_t>(options.frames_per_measurement), sonar_cfg);
    std::array<Measurement, 2> m{};
    for (size_t i = 0; i < 2; ++i) {
      m[i].pair = i == 0 ? Pair::LeftToLeft : Pair::RightToRight;
      m[i].echo_count = 1;
      m[i].echoes_m[0] = sonar[i];
    }
    model.set_odometry({state.robot.x, state.robot.y, state.robot.theta});
    Posture posture;  // what nao/sensors carries: LoLA Angles, shoulder joints
    posture.angle_x_rad = state.torso_angle_x;
    posture.angle_y_rad = state.torso_angle_y;
    posture.shoulder_pitch_rad = {state.joints[naostack::geometry::LShoulderPitch],
                                  state.joints[naostack::geometry::RShoulderPitch]};
    posture.shoulder_roll_rad = {state.joints[naostack::geometry::LShoulderRoll],
                                 state.joints[naostack::geometry::RShoulderRoll]};
    model.set_posture(posture);
    const auto obs = model.update(static_cast<uint64_t>(std::llround(t * 1e9)), m);
    ++updates;
    reported_counts.push_back(static_cast<double>(obs.size()));

    // One-to-one matching, nearest pairs first.
    std::fill(match_of_truth.begin(), match_of_truth.end(), -1);
    std::vector<char> obs_used(obs.size(), 0);
    struct Pair2 {
      double d;
      size_t truth, ob;
    };
    std::vector<Pair2> pairs;
    for (size_t i = 0; i < truths.size(); ++i) {
      for (size_t j = 0; j < obs.size(); ++j) {
        const double d = std::hypot(obs[j].x_m - rel[i].x(), obs[j].y_m - rel[i].y());
        if (d < options.match_m) pairs.push_back({d, i, j});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair2& a, const Pair2& b) { return a.d < b.d; });
    std::vector<double> err_of_truth(truths.size(), -1);
    for (const auto& p : pairs) {
      if (match_of_truth[p.truth] >= 0 || obs_used[p.ob]) continue;
      match_of_truth[p.truth] = static_cast<int>(p.ob);
      obs_used[p.ob] = 1;
      err_of_truth[p.truth] = p.d;
    }
    cur_false.clear();
    for (size_t j = 0; j < obs.size(); ++j) {
      if (obs_used[j]) continue;
      ++false_total;
      const Eigen::Vector2d w = state.robot.to_field({obs[j].x_m, obs[j].y_m});
      bool seen_before = false;
      for (const auto& q : prev_false) seen_before = seen_before || (q - w).norm() < options.match_m;
      if (!seen_before) ++false_events;
      cur_false.push_back(w);
    }
    std::swap(prev_false, cur_false);

    for (size_t i = 0; i < truths.size(); ++i) {
      Track& tr = tracks[i];
      const bool matched = match_of_truth[i] >= 0;
      if (heard[i]) {
        if (tr.first_heard < 0) tr.first_heard = t;
        ++tr.heard_updates;
        if (tr.detected_at < 0 && matched) tr.detected_at = t;
        if (tr.detected_at >= 0) {
          ++tr.heard_after_detection;
          if (matched) {
            ++tr.matched_heard;
            tr.errors.push_back(err_of_truth[i]);
            all_errors.push_back(err_of_truth[i]);
          }
        }
        tr.unheard_since = -1;
      } else if (tr.heard_last && matched) {
        tr.unheard_since = t;  // it left the cones while in the grid
      }
      if (!heard[i] && tr.unheard_since >= 0) {
        if (matched) {
          tr.kept_max = std::max(tr.kept_max, t - tr.unheard_since);
        } else {
          tr.unheard_since = -1;
        }
      }
      tr.heard_last = heard[i];
    }
  }

  EvalResult r;
  r.scenario = scenario.name;
  r.duration_s = duration;
  r.updates = updates;
  for (size_t i = 0; i < truths.size(); ++i) {
    const Track& tr = tracks[i];
    if (tr.first_heard < 0) continue;
    ObstacleEval e;
    e.id = truths[i].id;
    e.kind = truths[i].kind;
    e.heard_s = tr.heard_updates * period;
    e.detected = tr.detected_at >= 0;
    e.detection_delay_s = e.detected ? tr.detected_at - tr.first_heard : -1;
    e.median_error_m = percentile(tr.errors, 0.5);
    e.p90_error_m = percentile(tr.errors, 0.9);
    e.matched_fraction =
        tr.heard_after_detection ? static_cast<double>(tr.matched_heard) / tr.heard_after_detection : 0;
    e.kept_after_leaving_s = tr.kept_max;
    e.kept_at_end = tr.unheard_since >= 0;
    r.obstacles.push_back(e);
  }
  r.false_per_min = duration > 0 ? static_cast<double>(false_events) / (duration / 60.0) : 0;
  r.mean_false = updates ? static_cast<double>(false_total) / updates : 0;
  r.median_reported = percentile(reported_counts, 0.5);
  r.median_error_m = percentile(all_errors, 0.5);
  r.tilted = model.tilted();
  r.floor_echoes = model.floor_echoes();
  r.arm_echoes = model.arm_echoes();
  return r;
}

std::string EvalResult::to_json() const
{
  std::string s = "{\"scenario\":\"" + escape(scenario) + "\",\"duration_s\":" + num(duration_s) +
                  ",\"updates\":" + std::to_string(updates) + ",\"obstacles\":[";
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const auto& o = obstacles[i];
    if (i) s += ',';
    s += "{\"id\":" + std::to_string(o.id) + ",\"kind\":\"" + o.kind + "\",\"heard_s\":" + num(o.heard_s) +
         ",\"detected\":" + (o.detected ? "true" : "false") +
         ",\"detection_delay_s\":" + (o.detected ? num(o.detection_delay_s) : "null") +
         ",\"median_error_m\":" + (o.median_error_m >= 0 ? num(o.median_error_m) : "null") +
         ",\"p90_error_m\":" + (o.p90_error_m >= 0 ? num(o.p90_error_m) : "null") +
         ",\"matched_fraction\":" + num(o.matched_fraction) +
         ",\"kept_after_leaving_s\":" + num(o.kept_after_leaving_s) +
         ",\"kept_at_end\":" + (o.kept_at_end ? "true" : "false") + "}";
  }
  s += "],\"false_obstacles_per_min\":" + num(false_per_min) + ",\"mean_false_obstacles\":" + num(mean_false) +
       ",\"median_reported\":" + num(median_reported) +
       ",\"median_error_m\":" + (median_error_m >= 0 ? num(median_error_m) : "null") +
       ",\"tilted\":" + std::to_string(tilted) + ",\"floor_echoes\":" + std::to_string(floor_echoes) +
       ",\"arm_echoes\":" + std::to_string(arm_echoes) + "}";
  return s;
}

}  // namespace naostack::us_obstacles
