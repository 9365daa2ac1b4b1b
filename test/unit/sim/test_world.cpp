// Scenario files, paths, world state and sonar of the sim world.
#include <cmath>
#include <filesystem>
#include <set>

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
// The cone geometry alone: no floor, dropouts, cross-talk or arm echoes.
SonarConfig ideal_sonar()
{
  SonarConfig c = yaml_sonar();
  c.floor.probability = c.dropout_probability = c.crosstalk_probability = c.arm_probability = 0;
  return c;
}
// Our robot standing at the origin with extra keys under robot: and at the top.
Scenario robot_scenario(const std::string& robot_extra, const std::string& top = "")
{
  return parse_scenario("name: t\nseed: 7\nrobot:\n  path: [{t: 0, x: 0, y: 0, theta: 0}]\n" + robot_extra + top,
                        "inline");
}
// Fraction of n samples whose left (side 0) value comes from `source`.
double share(const World& w, const WorldState& st, const SonarConfig& c, EchoSource source, int side = 0, int n = 2000)
{
  int k = 0;
  for (int i = 0; i < n; ++i)
    k += w.sonar_echoes(st, static_cast<uint64_t>(i) * 8, c)[static_cast<size_t>(side)].source == source;
  return static_cast<double>(k) / n;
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

TEST(SimScenario, LookErrorsNameTheKey)
{
  expect_error(with("look: {glitter: 1}\n"), "look: unknown key 'glitter'");
  expect_error(with("look: {robots: cubes}\n"), "look.robots: expected nao or boxes");
  expect_error(with("look: {light: {shadows: 1.5}}\n"), "look.light.shadows: must be in");
  expect_error(with("look: {light: {elevation_deg: 5}}\n"), "look.light.elevation_deg: must be in");
  expect_error(with("look: {sun: [{x: 0}]}\n"), "look.sun[0]: missing key 'y'");
  expect_error(with("look: {jpeg: {step: 64}}\n"), "look.jpeg.step: must be in");
  expect_error(with("look: {walls: pink}\n"), "look.walls: unknown colour 'pink'");
  expect_error(with("robots: [{id: 1, pose: sitting, path: [{x: 1, y: 0}]}]\n"), "robots[0].pose: unknown pose");
  // Without a look: the classic one.
  EXPECT_FALSE(parse_scenario(with(""), "t.yaml").look.enabled);
}

TEST(SimScenario, ShippedLookScenariosNameTheirConditions)
{
  auto look = [](const char* name) { return load_scenario(scenarios_dir() / (std::string(name) + ".yaml")); };
  for (const char* n :
       {"nao_crowded", "nao_overexposed", "nao_dim", "nao_sun_shadows", "nao_fallen_walking", "nao_drift_jpeg"}) {
    const Scenario s = look(n);
    EXPECT_TRUE(s.look.enabled && s.look.nao_robots) << n;
    EXPECT_GT(s.look.stripe_contrast, 0) << n;
    EXPECT_GT(s.look.line_wear, 0) << n;
  }
  EXPECT_GE(look("nao_overexposed").lighting.brightness, 1.5);
  EXPECT_FALSE(look("nao_overexposed").look.sun.empty());
  EXPECT_LE(look("nao_dim").lighting.brightness, 0.5);
  EXPECT_GT(look("nao_dim").look.jpeg_step, 0);
  const Scenario sun = look("nao_sun_shadows");
  EXPECT_LE(sun.look.light_elevation_rad, 0.5);
  EXPECT_GE(sun.look.shadow_strength, 0.5);
  EXPECT_GE(sun.look.people, 10);
  std::set<RobotPose> poses;
  for (const RobotSpec& r : look("nao_fallen_walking").robots)
    poses.insert(r.posture_given ? r.posture : RobotPose::Walking);
  EXPECT_EQ(poses.size(), 4u);  // fallen front, back, side; walking
  const Scenario drift = look("nao_drift_jpeg");
  EXPECT_GT(drift.look.exposure_drift, 0);
  EXPECT_GT(drift.look.white_balance_drift, 0);
  EXPECT_GT(drift.look.jpeg_step, 0);
  EXPECT_TRUE(look("nao_crowded").look.furniture);
}

TEST(SimWorld, PeopleStandBeyondTheCarpetSeeded)
{
  const Scenario s = parse_scenario(with("look: {people: 30}\n"), "t.yaml");
  World a(s), b(s);
  ASSERT_EQ(a.people().size(), 30u);
  for (size_t i = 0; i < a.people().size(); ++i) {
    const auto& p = a.people()[i];
    EXPECT_FALSE(a.own_field().inside_carpet({p.pose.x, p.pose.y})) << i;
    EXPECT_GT(p.pose.x, a.room_min().x());
    EXPECT_LT(p.pose.y, a.room_max().y());
    EXPECT_EQ(p.pose.x, b.people()[i].pose.x);
    EXPECT_EQ(p.height_m, b.people()[i].height_m);
  }
  Scenario other = s;
  other.seed += 1;
  EXPECT_NE(World(other).people()[0].pose.x, a.people()[0].pose.x);
  // They are solids (casting shadows), not obstacles of the ground truth.
  WorldState st;
  a.at(0, st);
  std::vector<Solid> solids;
  a.solids(st, solids);
  size_t person_parts = 0;
  for (const Solid& sd : solids) person_parts += sd.kind == Solid::Ellipsoid && sd.obstacle < 0 && sd.casts_shadow;
  EXPECT_EQ(person_parts, 30u * 9u);  // legs, arms, hands, body, head, hair
}

TEST(SimWorld, RobotsWalkWhileTheirPathMovesUnlessAPoseIsGiven)
{
  World w(parse_scenario(with("robots:\n"
                              "  - {id: 1, path: [{t: 0, x: 0, y: 0}, {t: 10, x: 2, y: 0}]}\n"
                              "  - {id: 2, path: [{t: 0, x: 1, y: 1}]}\n"
                              "  - {id: 3, pose: fallen_back, path: [{t: 0, x: 0, y: 1}, {t: 10, x: 2, y: 1}]}\n"),
                         "t.yaml"));
  WorldState st;
  w.at(5, st);
  EXPECT_EQ(st.obstacles[0].posture, RobotPose::Walking);
  EXPECT_EQ(st.obstacles[1].posture, RobotPose::Standing);
  EXPECT_EQ(st.obstacles[2].posture, RobotPose::FallenBack);
  w.at(11, st);  // the path has ended
  EXPECT_EQ(st.obstacles[0].posture, RobotPose::Standing);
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
    const auto d = w.sonar(st, 0, ideal_sonar());
    // Both cones overlap straight ahead: the robot's front is 1.0 - 0.15 from the torso, the
    // sensors sit 0.05 m in front of it.
    EXPECT_NEAR(d[0], 1.0 - World::kRobotRadius - 0.0507, 0.05);
    EXPECT_NEAR(d[1], 1.0 - World::kRobotRadius - 0.0507, 0.05);
  }
  {
    World w = world_with("robots: [{id: 1, path: [{x: 0.7, y: 0.8}]}]\n");  // 49 deg left
    w.at(0, st);
    SonarConfig near = ideal_sonar();
    near.max_m = 3.0;  // beyond the goal posts 4.5 m ahead
    const auto d = w.sonar(st, 0, near);
    EXPECT_LT(d[0], 1.2f);
    EXPECT_FLOAT_EQ(d[1], 3.0f);  // outside the right cone (-67.5..22.5 deg): no echo
  }
  {
    World w = world_with("");
    w.at(0, st);
    // No robots: the opponent goal's posts (4.55 m ahead, 0.8 m to each side) echo.
    const auto d = w.sonar(st, 0, ideal_sonar());
    const double post = std::hypot(4.55 - 0.0507, 0.8 - 0.03785) - 0.05;  // nearer post, its radius
    EXPECT_NEAR(d[0], post, 0.05);
    EXPECT_NEAR(d[1], post, 0.05);
    SonarConfig near = ideal_sonar();
    near.max_m = 3.0;
    EXPECT_FLOAT_EQ(w.sonar(st, 0, near)[0], 3.0f);  // nothing within range: the no-echo value
  }
  {
    // Too close: clamped to the minimum distance.
    World w = world_with("robots: [{id: 1, path: [{x: 0.3, y: 0.0}]}]\n");
    w.at(0, st);
    EXPECT_FLOAT_EQ(w.sonar(st, 3, ideal_sonar())[0], 0.2f);
  }
  // Seeded: same sample index, same value.
  World w = world_with("robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n");
  w.at(0, st);
  EXPECT_EQ(w.sonar(st, 42, ideal_sonar())[0], w.sonar(st, 42, ideal_sonar())[0]);
  EXPECT_NE(w.sonar(st, 42, ideal_sonar())[0], w.sonar(st, 43, ideal_sonar())[0]);
}

TEST(SimWorld, FloorEchoComesNearerAsTheTorsoPitchesForward)
{
  SonarConfig c = yaml_sonar();
  c.floor.probability = 1;
  c.floor.noise_sigma_m = 0;
  c.dropout_probability = c.crosstalk_probability = 0;
  WorldState st;
  auto floor_at = [&](const std::string& robot_extra) {
    World w(robot_scenario(robot_extra));
    w.at(0, st);
    const auto e = w.sonar_echoes(st, 0, c);
    EXPECT_EQ(e[0].source, EchoSource::Floor) << robot_extra;
    EXPECT_FLOAT_EQ(e[0].distance_m, e[1].distance_m);  // upright: both sides alike
    return static_cast<double>(e[0].distance_m);
  };
  // Upright: sonar (z_m above the torso) over the floor, 17 deg down (tilt + edge): ~1.3 m,
  // beyond §2.1's 1.2 m cap.
  const double upright = floor_at("");
  const double h = geometry::torso_height_m(st.joints, 0, 0) + c.z_m;
  EXPECT_NEAR(upright, h / std::sin(c.tilt_rad + c.floor.edge_rad), 0.005);
  EXPECT_GT(upright, 1.2);
  EXPECT_LT(upright, 1.4);
  // Leaning 3 deg forward (a walk): inside the grid's range.
  const double lean = floor_at("  pitch_rad: 0.0524\n");
  EXPECT_LT(lean, 1.15);
  EXPECT_GT(lean, 1.0);
  // Leaning back: the cones' lower edge no longer meets the floor within max_range_m.
  World w(robot_scenario("  pitch_rad: -0.3\n"));
  w.at(0, st);
  const auto e = w.sonar_echoes(st, 0, c);
  EXPECT_NE(e[0].source, EchoSource::Floor);
}

TEST(SimWorld, FloorEchoesAreRandomAtTheConfiguredRate)
{
  SonarConfig c = yaml_sonar();
  c.dropout_probability = c.crosstalk_probability = 0;
  World w(robot_scenario(""));
  WorldState st;
  w.at(0, st);
  EXPECT_NEAR(share(w, st, c, EchoSource::Floor), c.floor.probability, 0.03);
  EXPECT_GT(c.floor.probability, 0.1);  // the shipped model has floor echoes
}

TEST(SimWorld, DropoutsReadTheNoEchoValue)
{
  SonarConfig c = ideal_sonar();
  c.dropout_probability = 0.05;
  World w(robot_scenario("", "robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n"));
  WorldState st;
  w.at(0, st);
  EXPECT_NEAR(share(w, st, c, EchoSource::Dropout), 0.05, 0.015);
  EXPECT_NEAR(share(w, st, c, EchoSource::Obstacle), 0.95, 0.015);
  for (uint64_t i = 0; i < 400; ++i) {
    const auto e = w.sonar_echoes(st, i, c)[0];
    if (e.source == EchoSource::Dropout) {
      EXPECT_FLOAT_EQ(e.distance_m, static_cast<float>(c.max_m));
    }
  }
}

TEST(SimWorld, CrosstalkGivesTheOtherSidesEcho)
{
  // A robot heard by the right cone only (45 deg right, 0.9 m): the left receiver hears nothing
  // but, at the cross-talk rate, the right transmitter's echo off it.
  SonarConfig c = ideal_sonar();
  c.max_m = 3.0;  // the goal posts 4.5 m ahead stay out of range
  c.crosstalk_probability = 0.1;
  World w(robot_scenario("", "robots: [{id: 1, path: [{x: 0.65, y: -0.65}]}]\n"));
  WorldState st;
  w.at(0, st);
  EXPECT_NEAR(share(w, st, c, EchoSource::Crosstalk, 0), 0.1, 0.02);
  EXPECT_EQ(share(w, st, c, EchoSource::Crosstalk, 1), 0.0);  // the left cone hears nothing to give
  for (uint64_t i = 0; i < 400; ++i) {
    const auto e = w.sonar_echoes(st, i, c);
    if (e[0].source != EchoSource::Crosstalk) {
      EXPECT_FLOAT_EQ(e[0].distance_m, 3.0f);
      continue;
    }
    EXPECT_EQ(e[1].source, EchoSource::Obstacle);
    EXPECT_NEAR(e[0].distance_m, e[1].distance_m + 0.03785, 0.05);  // half the way between the pairs longer
  }
}

TEST(SimWorld, ArmsHeldInFrontEchoAndHangingArmsDoNot)
{
  SonarConfig c = ideal_sonar();
  c.arm_probability = 0.8;
  WorldState st;
  World down(robot_scenario(""));
  down.at(0, st);
  EXPECT_EQ(share(down, st, c, EchoSource::Arm, 0), 0.0);
  EXPECT_EQ(share(down, st, c, EchoSource::Arm, 1), 0.0);
  World forward(robot_scenario("  arms: forward\n", "robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n"));
  forward.at(0, st);
  EXPECT_LT(st.joints[geometry::LShoulderPitch], 0.5f);  // the joint angles say so
  for (int side = 0; side < 2; ++side) {
    EXPECT_NEAR(share(forward, st, c, EchoSource::Arm, side), 0.8, 0.03);
    for (uint64_t i = 0; i < 200; ++i) {
      const auto e = forward.sonar_echoes(st, i, c)[static_cast<size_t>(side)];
      if (e.source == EchoSource::Arm) {
        // First echo only: the arm, a hand's length ahead, hides the robot at 1 m.
        EXPECT_GE(e.distance_m, static_cast<float>(c.min_m));
        EXPECT_LT(e.distance_m, 0.3f);
      } else {
        EXPECT_NEAR(e.distance_m, 1.0 - World::kRobotRadius - 0.0507, 0.05);
      }
    }
  }
}

TEST(SimWorld, FallenForwardTheSonarHearsTheFloorUnderItsChest)
{
  SonarConfig c = yaml_sonar();
  c.floor.probability = 1;
  c.dropout_probability = c.crosstalk_probability = 0;
  World w(robot_scenario("  fall: {t: 1.0, direction: forward, duration_s: 0.8}\n",
                         "robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n"));
  WorldState st;
  w.at(0.5, st);
  EXPECT_EQ(st.torso_angle_y, 0.0);
  EXPECT_EQ(w.sonar_echoes(st, 0, c)[0].source, EchoSource::Obstacle);
  w.at(1.4, st);  // half-way down: the floor about half a metre ahead
  EXPECT_NEAR(st.torso_angle_y, 3.14159265 / 4, 1e-6);
  const auto mid = w.sonar_echoes(st, 0, c);
  EXPECT_EQ(mid[0].source, EchoSource::Floor);
  EXPECT_LT(mid[0].distance_m, 0.6f);
  w.at(3.0, st);
  EXPECT_NEAR(st.torso_angle_y, 3.14159265 / 2, 1e-6);
  const auto lying = w.sonar_echoes(st, 0, c);
  EXPECT_EQ(lying[0].source, EchoSource::Floor);
  EXPECT_FLOAT_EQ(lying[0].distance_m, static_cast<float>(c.min_m));
  // Fallen backwards it looks at the ceiling: no echo.
  World back(
      robot_scenario("  fall: {t: 0.0, direction: backward}\n", "robots: [{id: 1, path: [{x: 1.0, y: 0.0}]}]\n"));
  back.at(2.0, st);
  EXPECT_NEAR(st.torso_angle_y, -3.14159265 / 2, 1e-6);
  EXPECT_EQ(back.sonar_echoes(st, 0, c)[0].source, EchoSource::None);
  const std::string robot = "name: t\nseed: 1\nrobot:\n  path: [{t: 0, x: 0, y: 0}]\n";
  expect_error(robot + "  fall: {t: 1, direction: up}\n", "robot.fall.direction: expected forward");
  expect_error(robot + "  fall: {direction: left}\n", "robot.fall: missing key 't'");
  expect_error(robot + "  pitch_rad: 1.2\n", "robot.pitch_rad");
  expect_error(robot + "  arms: up\n", "robot.arms: unknown arm posture");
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
