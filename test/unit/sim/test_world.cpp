// Scenario files, paths, world state and sonar of the sim world.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "sim/world/world.hpp"

using namespace naostack;
using namespace naostack::sim;

namespace {

// The sim's sonar as config/sim.yaml says.
SonarConfig yaml_sonar()
{
  return naostack::sim::sim_sonar(naostack::runtime::config_dir());
}
std::filesystem::path scenarios_dir()
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  return std::filesystem::path(c ? c : "config") / "scenarios";
}

const char* kMinimal = R"(
name: t
seed: 7
robot:
  path: [{t: 0, x: 0, y: 0, theta: 0}]
)";

std::string with(const std::string& extra)
{
  return std::string(kMinimal) + extra;
}

void expect_error(const std::string& yaml, const std::string& needle)
{
  try {
    parse_scenario(yaml, "test.yaml");
    ADD_FAILURE() << "no error, expected one with '" << needle << "'";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(SimScenario, ShippedScenariosLoad)
{
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(scenarios_dir())) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = load_scenario(e.path());
    EXPECT_EQ(s.name, e.path().stem().string());
    World w(s);
    WorldState st;
    w.at(1.0, st);
    EXPECT_EQ(st.obstacles.size(), s.robots.size());
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(SimScenario, ShippedScenariosCoverTheIssue)
{
  const Scenario crowded = load_scenario(scenarios_dir() / "crowded_field.yaml");
  EXPECT_GE(crowded.robots.size(), 8u);
  bool back = false;
  for (const auto& r : crowded.robots) back = back || r.arms == ArmPosture::Back;
  EXPECT_TRUE(back);
  const Scenario nb = load_scenario(scenarios_dir() / "neighbour_field.yaml");
  EXPECT_TRUE(nb.neighbour.enabled);
  EXPECT_LE(nb.neighbour.gap_m, 3.0);
  EXPECT_FALSE(nb.neighbour.barrier);
  EXPECT_TRUE(load_scenario(scenarios_dir() / "empty_field.yaml").robots.empty());
}

TEST(SimScenario, ErrorsNameFileAndKey)
{
  expect_error("name: x\nseed: 1\n", "missing key 'robot'");
  expect_error(with("colour_of_sky: blue\n"), "unknown key 'colour_of_sky'");
  expect_error(with("lighting: {brightness: bright}\n"), "lighting.brightness: wrong type");
  expect_error(with("robots: [{id: 1, jersey: pink, path: [{t: 0, x: 1, y: 0}]}]\n"),
               "robots[0].jersey: unknown colour 'pink'");
  expect_error(with("robots: [{id: 1, path: [{t: 0, x: 1}]}]\n"), "robots[0].path[0]: missing key 'y'");
  expect_error(with("robots: [{id: 1, path: [{t: 2, x: 1, y: 0}, {t: 1, x: 0, y: 0}]}]\n"),
               "keyframe times must increase");
  expect_error(with("robots: [{id: 1, path: [{x: 1, y: 0}]}, {id: 1, path: [{x: 2, y: 0}]}]\n"),
               "duplicate robot id 1");
  expect_error(with("neighbour: {side: up, gap_m: 3}\n"), "neighbour.side");
  expect_error(with("robots: [{id: 1, arms: sideways, path: [{x: 1, y: 0}]}]\n"), "unknown arm posture");
  expect_error("name: [unclosed\n", "YAML error");
  EXPECT_THROW(load_scenario("/nonexistent/x.yaml"), ScenarioError);
}

TEST(SimScenario, PathInterpolatesAndHolds)
{
  Path p;
  p.keys = {{0, {0, 0, 0}}, {10, {5, -5, 3.0}}, {20, {5, -5, -3.0}}};
  EXPECT_NEAR(p.at(5).x, 2.5, 1e-12);
  EXPECT_NEAR(p.at(5).y, -2.5, 1e-12);
  EXPECT_NEAR(p.at(-1).x, 0, 1e-12);
  EXPECT_NEAR(p.at(99).x, 5, 1e-12);
  // Heading takes the short way round (3.0 -> -3.0 through pi).
  EXPECT_GT(std::abs(p.at(15).theta), 3.0);
  const Pose2 v = p.velocity(5);
  EXPECT_NEAR(std::hypot(v.x, v.y), std::hypot(0.5, 0.5), 1e-6);
  p.loop = true;
  EXPECT_NEAR(p.at(25).x, p.at(5).x, 1e-12);
}

TEST(SimWorld, StateFollowsScenario)
{
  const Scenario s = parse_scenario(with(R"(
robots: [{id: 4, jersey: red, arms: back, path: [{t: 0, x: 1, y: 2, theta: 0.5}, {t: 10, x: 3, y: 2, theta: 0.5}]}]
ball: {path: [{t: 0, x: 0.5, y: -0.5}]}
lighting: {brightness: 0.8, variation: 0.25, period_s: 4}
)"),
                                    "inline");
  World w(s);
  WorldState st;
  w.at(5.0, st);
  ASSERT_EQ(st.obstacles.size(), 1u);
  EXPECT_EQ(st.obstacles[0].id, 4u);
  EXPECT_NEAR(st.obstacles[0].pose.x, 2.0, 1e-12);
  EXPECT_EQ(st.obstacles[0].arms, ArmPosture::Back);
  EXPECT_NEAR(st.ball.x(), 0.5, 1e-12);
  w.at(1.0, st);  // a quarter period: the brightness peak
  EXPECT_NEAR(st.brightness, 0.8 * 1.25, 1e-9);
  // The carpet labels: a line at the halfway line, carpet next to it, floor outside the carpet.
  EXPECT_EQ(w.label_at({0.0, 1.0}), World::Line);
  EXPECT_EQ(w.label_at({0.3, 1.0}), World::Carpet);
  EXPECT_EQ(w.label_at({0.0, 3.6}), World::Carpet);
  EXPECT_EQ(w.label_at({0.0, 3.8}), World::Floor);
  EXPECT_EQ(w.label_at({0.75, 0.0}), World::Line);  // centre circle
}

TEST(SimWorld, NeighbourFieldSitsAtTheGap)
{
  World w(parse_scenario(with("neighbour: {side: left, gap_m: 3.0}\n"), "inline"));
  ASSERT_EQ(w.fields().size(), 2u);
  EXPECT_NEAR(w.fields()[1].pose.y, 3.7 + 3.0 + 3.7, 1e-12);
  EXPECT_EQ(w.label_at({0.0, 5.0}), World::Floor);           // in the gap
  EXPECT_EQ(w.label_at({0.0, 10.4}), World::NeighbourLine);  // its halfway line
  EXPECT_EQ(w.label_at({0.3, 10.4}), World::NeighbourCarpet);
}

TEST(SimWorld, SonarHearsWhatIsInItsCone)
{
  auto world_with = [](const std::string& robots) { return World(parse_scenario(with(robots), "inline")); };
  WorldState st;
  {
    World w = world_with("robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n");
    w.at(0, st);
    const auto d = w.sonar(st, 0, yaml_sonar());
    // Both cones overlap straight ahead: the robot's front is 1.0 - 0.15 from the torso, the
    // sensors sit 0.05 m in front of it.
    EXPECT_NEAR(d[0], 1.0 - World::kRobotRadius - 0.0507, 0.05);
    EXPECT_NEAR(d[1], 1.0 - World::kRobotRadius - 0.0507, 0.05);
  }
  {
    World w = world_with("robots: [{id: 1, path: [{x: 0.7, y: 0.8}]}]\n");  // 49 deg left
    w.at(0, st);
    SonarConfig near = yaml_sonar();
    near.max_m = 3.0;  // beyond the goal posts 4.5 m ahead
    const auto d = w.sonar(st, 0, near);
    EXPECT_LT(d[0], 1.2f);
    EXPECT_FLOAT_EQ(d[1], 3.0f);  // outside the right cone (-67.5..22.5 deg): no echo
  }
  {
    World w = world_with("");
    w.at(0, st);
    // No robots: the opponent goal's posts (4.55 m ahead, 0.8 m to each side) echo.
    const auto d = w.sonar(st, 0, yaml_sonar());
    const double post = std::hypot(4.55 - 0.0507, 0.8 - 0.03785) - 0.05;  // nearer post, its radius
    EXPECT_NEAR(d[0], post, 0.05);
    EXPECT_NEAR(d[1], post, 0.05);
    SonarConfig near = yaml_sonar();
    near.max_m = 3.0;
    EXPECT_FLOAT_EQ(w.sonar(st, 0, near)[0], 3.0f);  // nothing within range: the no-echo value
  }
  {
    // Too close: clamped to the minimum distance.
    World w = world_with("robots: [{id: 1, path: [{x: 0.3, y: 0.0}]}]\n");
    w.at(0, st);
    EXPECT_FLOAT_EQ(w.sonar(st, 3, yaml_sonar())[0], 0.2f);
  }
  // Seeded: same sample index, same value.
  World w = world_with("robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n");
  w.at(0, st);
  EXPECT_EQ(w.sonar(st, 42, yaml_sonar())[0], w.sonar(st, 42, yaml_sonar())[0]);
  EXPECT_NE(w.sonar(st, 42, yaml_sonar())[0], w.sonar(st, 43, yaml_sonar())[0]);
}

TEST(SimWorld, CameraMatrixFollowsHead)
{
  World w(parse_scenario(with("") + "", "inline"));
  Scenario s = parse_scenario(std::string(R"(
name: t
seed: 7
robot:
  path: [{t: 0, x: 0, y: 0, theta: 0}]
  head: {yaw_amplitude_rad: 0.5, yaw_period_s: 4, pitch_rad: 0.2}
)"),
                              "inline");
  World wh(s);
  WorldState st;
  wh.at(1.0, st);  // quarter period: yaw at its amplitude
  EXPECT_NEAR(st.joints[geometry::HeadYaw], 0.5, 1e-6);
  EXPECT_NEAR(st.joints[geometry::HeadPitch], 0.2, 1e-6);
  const auto cm = wh.camera_matrix(st, geometry::CameraId::Upper);
  const auto expect = geometry::standing_camera_matrix(geometry::CameraId::Upper, 0.5, 0.2);
  EXPECT_TRUE(cm.camera_to_ground.matrix().isApprox(expect.camera_to_ground.matrix(), 1e-6));
}
