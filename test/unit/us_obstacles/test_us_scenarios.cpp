// The model against a geometric sonar of its own (the sim world's sonar is exercised by
// naostack-eval-us and the integration test): obstacles are discs, each cone of a NAO V6
// (left-to-left, right-to-right) reports the distance to the nearest disc surface inside its
// 90 deg opening, 5 m when there is none (what LoLA sends without an echo), 0.2 m at the least.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "services/us_obstacles/us_obstacles.hpp"
#include "test/support/params.hpp"

namespace us = naostack::us_obstacles;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Disc {
  double x, y, r;
};

// Distance along rays of the cone (1 deg apart) to the nearest disc.
double sonar(const us::Pose2& robot, const us::Cone& cone, const std::vector<Disc>& discs)
{
  const double c = std::cos(robot.theta_rad), s = std::sin(robot.theta_rad);
  const double ox = robot.x_m + c * cone.x_m - s * cone.y_m;
  const double oy = robot.y_m + s * cone.x_m + c * cone.y_m;
  double best = 5.0;
  const int steps = static_cast<int>(std::lround(cone.opening_rad * 180 / kPi));
  for (int i = 0; i <= steps; ++i) {
    const double a = robot.theta_rad + cone.angle_rad - cone.opening_rad / 2 + cone.opening_rad * i / steps;
    const double dx = std::cos(a), dy = std::sin(a);
    for (const auto& d : discs) {
      const double px = d.x - ox, py = d.y - oy;
      const double along = px * dx + py * dy;
      const double perp2 = px * px + py * py - along * along;
      if (along <= 0 || perp2 > d.r * d.r) continue;
      best = std::min(best, along - std::sqrt(d.r * d.r - perp2));
    }
  }
  return best < 5.0 ? std::max(best, 0.2) : best;  // the NAO's sonar reports 0.2 m at the least
}

struct Scenario {
  us::Config config;
  std::function<us::Pose2(double)> path = [](double) { return us::Pose2{}; };
  std::vector<Disc> discs;
  double noise_m = 0.01;
  double period_s = 0.096;  // 8 LoLA frames: the sonar's ~10 Hz
};

struct Result {
  std::vector<us::Obstacle> obstacles;
  us::Pose2 pose;
};

// Runs the model from t = 0 to `until_s`, calling `at` after every sonar update.
Result simulate(const Scenario& run, double until_s,
                const std::function<void(double, const us::UsObstacleModel&, const us::Pose2&)>& at = {})
{
  us::UsObstacleModel model(run.config);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, run.noise_m);
  us::Pose2 pose;
  for (double t = 0; t <= until_s + 1e-9; t += run.period_s) {
    pose = run.path(t);
    model.set_odometry(pose);
    std::array<us::Measurement, 2> m{};
    for (int i = 0; i < 2; ++i) {
      m[i].pair = static_cast<us::Pair>(i);
      m[i].echo_count = 1;
      const double d = sonar(pose, run.config.cones[i], run.discs);
      m[i].echoes_m[0] = static_cast<float>(d < 5.0 ? d + noise(rng) : d);
    }
    model.update(static_cast<uint64_t>(t * 1e9), m);
    if (at) at(t, model, pose);
  }
  Result r;
  r.obstacles.assign(model.obstacles().begin(), model.obstacles().end());
  r.pose = pose;
  return r;
}

// config/us_obstacles.yaml, as the robot runs it.
us::Config v6_config()
{
  return naostack::test::service_params(us::config_table(), "us_obstacles");
}

// The true disc centre relative to the robot.
void relative(const us::Pose2& p, const Disc& d, double& x, double& y)
{
  const double c = std::cos(p.theta_rad), s = std::sin(p.theta_rad);
  const double dx = d.x - p.x_m, dy = d.y - p.y_m;
  x = c * dx + s * dy;
  y = -s * dx + c * dy;
}

double nearest(const std::vector<us::Obstacle>& obs, double x, double y)
{
  double best = 1e9;
  for (const auto& o : obs) best = std::min(best, std::hypot(o.x_m - x, o.y_m - y));
  return best;
}

}  // namespace

TEST(UsScenario, StaticRobotInFrontIsFoundWithinTenCentimetres)
{
  for (double d : {0.3, 0.5, 0.8, 1.0, 1.2}) {
    Scenario run;
    run.config = v6_config();
    run.discs = {{d, 0.0, 0.15}};
    const auto r = simulate(run, 3.0);
    ASSERT_EQ(r.obstacles.size(), 1u) << "at " << d << " m";
    EXPECT_LT(std::hypot(r.obstacles[0].x_m - d, r.obstacles[0].y_m), 0.1)
        << "at " << d << " m: found at " << r.obstacles[0].x_m << ", " << r.obstacles[0].y_m;
  }
}

TEST(UsScenario, ObstacleToTheSideIsFoundOnItsSide)
{
  Scenario run;
  run.config = v6_config();
  run.discs = {{0.6, 0.45, 0.15}};  // 37 deg to the left: only the left cone sees it
  const auto r = simulate(run, 3.0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_GT(r.obstacles[0].y_m, 0.2);
  EXPECT_LT(std::hypot(r.obstacles[0].x_m - 0.6, r.obstacles[0].y_m - 0.45), 0.25);
}

TEST(UsScenario, EmptyFieldGivesNoObstacle)
{
  Scenario run;
  run.config = v6_config();
  run.path = [](double t) { return us::Pose2{0.2 * t, 0, 0.1 * t}; };
  simulate(run, 10.0, [](double t, const us::UsObstacleModel& m, const us::Pose2&) {
    ASSERT_EQ(m.obstacles().size(), 0u) << "at " << t << " s";
  });
}

TEST(UsScenario, TwoRobotsHalfAMetreApartAreTwo)
{
  // One front-left, seen by the left cone only; one 0.5 m from it, behind, that only the right
  // cone sees first. The left cone's arc lies closer than the right one's: two clusters.
  Scenario run;
  run.config = v6_config();
  run.discs = {{0.5, 0.45, 0.15}, {0.9, 0.15, 0.15}};
  ASSERT_NEAR(std::hypot(0.4, 0.3), 0.5, 1e-9);
  const auto r = simulate(run, 3.0);
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_LT(nearest(r.obstacles, 0.5, 0.45), 0.1);
  // The other is placed by its range; its bearing is only known to lie inside the right cone.
  const auto& far =
      std::hypot(r.obstacles[0].x_m, r.obstacles[0].y_m) > std::hypot(r.obstacles[1].x_m, r.obstacles[1].y_m)
          ? r.obstacles[0]
          : r.obstacles[1];
  EXPECT_NEAR(std::hypot(far.x_m, far.y_m), std::hypot(0.9, 0.15), 0.1);
  const double bearing = std::atan2(far.y_m, far.x_m);
  EXPECT_GT(bearing, -67.5 * kPi / 180);
  EXPECT_LT(bearing, 22.5 * kPi / 180);
}

TEST(UsScenario, TwoRobotsSideBySideMergeForAStaticV6)
{
  // A limit of two 90 deg cones, not of the grid: both see the nearer robot at the same range,
  // their arcs overlap, and a static robot cannot tell the two apart (the paper's four pairs and
  // motion help, §2.1 "sometimes even three robots can be distinguished").
  Scenario run;
  run.config = v6_config();
  run.discs = {{0.6, 0.25, 0.15}, {0.6, -0.25, 0.15}};
  const auto r = simulate(run, 3.0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].x_m, 0.6, 0.1);
  EXPECT_NEAR(r.obstacles[0].y_m, 0.0, 0.05);
}

TEST(UsScenario, WalkingPastKeepsTheObstacleUntilForgotten)
{
  // Walk 1.4 m forward at 0.2 m/s past an obstacle 0.45 m to the left of the path, then stand.
  Scenario run;
  run.config = v6_config();
  run.path = [](double t) { return us::Pose2{0.2 * std::min(t, 7.0), 0, 0}; };
  const Disc disc{0.9, 0.45, 0.15};
  run.discs = {disc};
  double left_cones_at = -1;  // when the disc was last inside a cone
  bool seen = false;
  bool kept_after_leaving = false;
  double gone_at = -1;
  simulate(run, 30.0, [&](double t, const us::UsObstacleModel& m, const us::Pose2& p) {
    double x = 0, y = 0;
    relative(p, disc, x, y);
    const bool in_cone = std::atan2(y, x) < 67.5 * kPi / 180 + 0.1;  // left cone edge + disc
    if (in_cone) left_cones_at = t;
    std::vector<us::Obstacle> obs(m.obstacles().begin(), m.obstacles().end());
    if (!obs.empty() && nearest(obs, x, y) < 0.2) seen = true;
    // One second after the disc left every cone it must still be in the grid, at its place.
    if (left_cones_at > 0 && t > left_cones_at + 1.0 && t < left_cones_at + 1.2) {
      kept_after_leaving = !obs.empty() && nearest(obs, x, y) < 0.25;
    }
    if (gone_at < 0 && left_cones_at > 0 && !in_cone && obs.empty()) gone_at = t;
  });
  EXPECT_TRUE(seen);
  ASSERT_GT(left_cones_at, 0);
  EXPECT_TRUE(kept_after_leaving);
  // Forgetting (one free entry per 2 s) removes it at the latest after 16 s.
  ASSERT_GT(gone_at, 0);
  EXPECT_GT(gone_at, left_cones_at + 1.2);
  EXPECT_LT(gone_at, left_cones_at + 16.5);
}

TEST(UsScenario, TurningInPlaceKeepsAStaticObstacleInPlace)
{
  // The grid never rotates: a robot turning 0.3 rad left sees the obstacle move to its right.
  Scenario run;
  run.config = v6_config();
  run.path = [](double t) { return us::Pose2{0, 0, t < 3 ? 0.0 : std::min(0.3, (t - 3) * 0.5)}; };
  run.discs = {{0.7, 0.0, 0.15}};
  const auto r = simulate(run, 4.0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.pose.theta_rad, 0.3, 1e-9);
  EXPECT_LT(nearest(r.obstacles, 0.7 * std::cos(0.3), -0.7 * std::sin(0.3)), 0.1);
}
