// The acceptance on sim scenarios, offline: the sim world's sonar (sim/world) through
// the shipped config/us_obstacles.yaml, scored by the evaluation naostack-eval-us prints.
#include <gtest/gtest.h>

#include "services/runtime/params.hpp"
#include "services/us_obstacles/eval.hpp"
#include "services/us_obstacles/node.hpp"

namespace us = naostack::us_obstacles;
using naostack::runtime::Params;

namespace {

us::Config shipped_config()
{
  return us::config_table().read(Params::load(std::string(NAOSTACK_SOURCE_CONFIG) + "/us_obstacles.yaml"));
}

// What the robot and the sim run: us_obstacles' sonar rate, the sim's sonar (config files).
us::EvalOptions robot_options()
{
  us::EvalOptions opt;
  opt.frames_per_measurement = us::node_table()
                                   .read(Params::load(std::string(NAOSTACK_SOURCE_CONFIG) + "/us_obstacles.yaml"))
                                   .frames_per_measurement;
  opt.sonar = naostack::sim::sim_sonar(NAOSTACK_SOURCE_CONFIG);
  return opt;
}

us::EvalResult run(const std::string& name, us::EvalOptions opt = robot_options(),
                   const us::Config& config = shipped_config())
{
  const std::string dir = name.rfind("us_", 0) == 0 ? NAOSTACK_US_SCENARIOS : NAOSTACK_SOURCE_CONFIG "/scenarios";
  return us::evaluate(naostack::sim::load_scenario(dir + "/" + name + ".yaml"), config, opt);
}

const us::ObstacleEval* find(const us::EvalResult& r, uint32_t id)
{
  for (const auto& o : r.obstacles) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

}  // namespace

TEST(UsEval, StaticRobotAheadFoundWithinTenCentimetresMedian)
{
  for (const char* name : {"us_front_030", "us_front_050", "us_front_080", "us_front_100", "us_front_120"}) {
    const auto r = run(name);
    SCOPED_TRACE(r.to_json());
    const auto* o = find(r, 1);
    ASSERT_NE(o, nullptr);
    EXPECT_TRUE(o->detected);
    EXPECT_LT(o->detection_delay_s, 1.0);
    EXPECT_GE(o->median_error_m, 0);
    EXPECT_LT(o->median_error_m, 0.1);
    EXPECT_EQ(r.median_reported, 1);
    EXPECT_EQ(r.false_per_min, 0);
  }
}

TEST(UsEval, TwoRobotsHalfAMetreApartAreReportedAsTwo)
{
  // The farther robot is placed by its range; its bearing is only known to the right cone's
  // width, so it matches within 0.6 m, not 0.3 m (README.md).
  us::EvalOptions opt = robot_options();
  opt.match_m = 0.6;
  const auto r = run("us_two_robots", opt);
  SCOPED_TRACE(r.to_json());
  EXPECT_EQ(r.median_reported, 2);
  ASSERT_NE(find(r, 1), nullptr);
  ASSERT_NE(find(r, 2), nullptr);
  EXPECT_TRUE(find(r, 1)->detected);
  EXPECT_TRUE(find(r, 2)->detected);
  EXPECT_LT(find(r, 1)->median_error_m, 0.1);
  EXPECT_GT(find(r, 2)->matched_fraction, 0.9);
  EXPECT_EQ(r.mean_false, 0);
}

TEST(UsEval, EmptyFieldGivesNoObstacle)
{
  for (const char* name : {"us_empty_walk", "empty_field"}) {
    const auto r = run(name);
    SCOPED_TRACE(r.to_json());
    EXPECT_GT(r.updates, 300);
    EXPECT_EQ(r.median_reported, 0);
    EXPECT_EQ(r.mean_false, 0);
    EXPECT_TRUE(r.obstacles.empty());
  }
}

TEST(UsEval, WalkingPastKeepsTheObstacleAfterItLeavesTheConesUntilForgotten)
{
  const auto r = run("us_walk_past");
  SCOPED_TRACE(r.to_json());
  const auto* o = find(r, 1);
  ASSERT_NE(o, nullptr);
  EXPECT_TRUE(o->detected);
  EXPECT_LT(o->median_error_m, 0.2);
  // Kept several seconds after the cones lost it (forgetting: one free entry per 2 s) ...
  EXPECT_GT(o->kept_after_leaving_s, 5.0);
  EXPECT_LT(o->kept_after_leaving_s, 16.5);
  // ... and forgotten before the end (20 s standing after passing it).
  EXPECT_FALSE(o->kept_at_end);
}

TEST(UsEval, FallenRobotsGridStaysFreeOfFloorEchoes)
{
  // Nothing is within range: while falling and lying on its front the sonar hears only the floor
  // (config/sim.yaml), which enters nothing.
  const auto r = run("us_fall_forward");
  SCOPED_TRACE(r.to_json());
  EXPECT_GT(r.tilted, 100u);  // ~10 s lying at two measurements per update
  EXPECT_EQ(r.mean_false, 0);
  EXPECT_EQ(r.false_per_min, 0);
  EXPECT_EQ(r.median_reported, 0);
  // Without the tilt limit the same fall leaves the floor in the grid.
  us::Config no_limit = shipped_config();
  no_limit.max_tilt_rad = 3.14159;
  const auto g = run("us_fall_forward", robot_options(), no_limit);
  SCOPED_TRACE(g.to_json());
  EXPECT_EQ(g.tilted, 0u);
  EXPECT_GT(g.mean_false, 0.1);
}

TEST(UsEval, FallingSidewaysKeepsTheObstacleAndAddsNothing)
{
  const auto r = run("us_fall_side");
  SCOPED_TRACE(r.to_json());
  EXPECT_GT(r.tilted, 100u);
  EXPECT_EQ(r.mean_false, 0);
  ASSERT_NE(find(r, 1), nullptr);
  EXPECT_TRUE(find(r, 1)->detected);
  EXPECT_GT(find(r, 1)->matched_fraction, 0.95);  // kept (not freed by the sky, not smeared by the floor)
  us::Config no_limit = shipped_config();
  no_limit.max_tilt_rad = 3.14159;
  const auto g = run("us_fall_side", robot_options(), no_limit);
  SCOPED_TRACE(g.to_json());
  EXPECT_GT(g.false_per_min, 0);
}

TEST(UsEval, LeaningWalkHearsTheFloorInRangeAndReportsNothing)
{
  const auto r = run("us_walk_lean");
  SCOPED_TRACE(r.to_json());
  EXPECT_GT(r.floor_echoes, 100u);  // the floor comes within the 1.2 m range ...
  EXPECT_EQ(r.tilted, 0u);          // ... at a walking tilt
  EXPECT_EQ(r.mean_false, 0);
  // Not gated (no floor expected), some floor echoes add up to false obstacles.
  us::Config no_floor = shipped_config();
  no_floor.floor_depression_rad = 0;
  const auto g = run("us_walk_lean", robot_options(), no_floor);
  SCOPED_TRACE(g.to_json());
  EXPECT_EQ(g.floor_echoes, 0u);
  EXPECT_GT(g.false_per_min, 0);
}

TEST(UsEval, ArmsHeldInFrontAreNotObstacles)
{
  const auto r = run("us_arms_forward");
  SCOPED_TRACE(r.to_json());
  EXPECT_GT(r.arm_echoes, 150u);  // most measurements are the arms (config/sim.yaml: 0.8 per cone)
  ASSERT_NE(find(r, 1), nullptr);
  EXPECT_TRUE(find(r, 1)->detected);  // the robot ahead is found from the rest
  EXPECT_LT(r.mean_false, 0.1);
  us::Config no_arms = shipped_config();
  no_arms.arm_echo_within_m = 0;
  const auto g = run("us_arms_forward", robot_options(), no_arms);
  SCOPED_TRACE(g.to_json());
  EXPECT_GT(g.mean_false, 0.5);  // the arms' close echoes keep strengthening what they touch
}

TEST(UsEval, AcceptanceScenariosHaveFewFalseObstaclesWithTheNaoV6Sonar)
{
  // Issue 22: <= 10 false obstacles per minute with the sonar as the hardware behaves
  // (config/sim.yaml) and every obstacle found that the paper's grid found on the ideal sonar
  // (docs/benchmarks.md: walk_past_obstacles 3 of 3, crowded_field 2 of 3).
  const auto w = run("walk_past_obstacles");
  SCOPED_TRACE(w.to_json());
  EXPECT_LE(w.false_per_min, 10);
  int found = 0;
  for (const auto& o : w.obstacles) found += o.detected && o.matched_fraction > 0.5;
  EXPECT_EQ(found, 3);
  const auto c = run("crowded_field");
  SCOPED_TRACE(c.to_json());
  EXPECT_LE(c.false_per_min, 10);
  ASSERT_NE(find(c, 1), nullptr);
  ASSERT_NE(find(c, 2), nullptr);
  EXPECT_GT(find(c, 1)->matched_fraction, 0.66);  // the ideal sonar's figures before issue 22
  EXPECT_GT(find(c, 2)->matched_fraction, 0.67);
}

TEST(UsParams, ShippedConfigIsThePapersAndBadValuesNameTheKey)
{
  const auto c = shipped_config();
  EXPECT_EQ(c.cells, 80);
  EXPECT_DOUBLE_EQ(c.size_m, 2.7);
  EXPECT_EQ(c.history, 16);
  EXPECT_EQ(c.occupied_threshold, 10);
  EXPECT_DOUBLE_EQ(c.max_distance_m, 1.2);
  EXPECT_DOUBLE_EQ(c.arc_thickness_m, 0.1);
  EXPECT_DOUBLE_EQ(c.forget_period_s, 2.0);
  EXPECT_NEAR(c.cones[0].angle_rad, 22.5 * 3.14159265358979 / 180, 1e-9);
  EXPECT_NEAR(c.cones[1].y_m, -0.03785, 1e-12);

  auto bad = [](const std::string& key, const std::string& yaml) {
    try {
      us::config_table().read(Params::from_string(yaml, "bad.yaml"));
      ADD_FAILURE() << "no error for " << key;
    } catch (const naostack::runtime::ParamError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.file(), "bad.yaml");
    }
  };
  std::string base =
      "grid: {cells: 80, size_m: 2.7}\nhistory: 16\noccupied_threshold: 10\nmax_distance_m: 1.2\n"
      "min_distance_m: 0.27\narc_thickness_m: 0.1\nforget_period_s: 2.0\nfurther_echoes_occupied: false\n"
      "min_cluster_cells: 1\nmerge_distance_m: 0.3\narc_narrowing_slack: 4\ncentre_depth_m: 0.125\n"
      "max_tilt_rad: 0.26\nfloor: {sonar_height_m: 0.377, depression_deg: 17.0, margin_m: 0.1}\n"
      "arms: {max_shoulder_pitch_rad: 0.8, max_shoulder_roll_rad: 0.8, echo_within_m: 0.35}\ncones:\n";
  for (const char* p : {"left_to_left", "right_to_right", "left_to_right", "right_to_left"}) {
    base += std::string("  ") + p + ": {x_m: 0.05, y_m: 0.0, angle_deg: 0.0, opening_deg: " +
            (std::string(p) == "left_to_right" ? "200.0" : "90.0") + "}\n";
  }
  bad("cones.left_to_right.opening_deg", base);
  std::string tilt = base;
  tilt.replace(tilt.find("200.0"), 5, "90.0");
  tilt.replace(tilt.find("max_tilt_rad: 0.26"), 18, "max_tilt_rad: -0.1");
  bad("max_tilt_rad", tilt);
  bad("max_distance_m", "grid: {cells: 80, size_m: 2.7}\nhistory: 16\noccupied_threshold: 10\n");  // missing
}
