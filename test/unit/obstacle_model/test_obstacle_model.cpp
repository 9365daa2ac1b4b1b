// Unit tests of the obstacle fusion: one tracked obstacle per real obstacle whichever sensors see
// it, merging, forgetting, odometry, velocity, bumper and arm contact.
#include <gtest/gtest.h>

#include <random>

#include "services/obstacle_model/obstacle_model.hpp"
#include "services/runtime/params.hpp"

namespace om = naostack::obstacle_model;

namespace {

// config/obstacle_model.yaml, what the robot runs (ctest sets NAOSTACK_CONFIG_DIR).
om::Params yaml_params()
{
  static const auto params = naostack::runtime::Params::load(naostack::runtime::config_dir() / "obstacle_model.yaml");
  return om::params_table().read(params);
}

constexpr uint64_t kMs = 1'000'000;
constexpr uint64_t kT0 = 5'000 * kMs;

om::Measurement sonar(double x, double y, const om::Params& p)
{
  Eigen::Matrix2d c = Eigen::Vector2d(0.04, 0.09).asDiagonal();
  return om::sonar_measurement({x, y}, c, p);
}

}  // namespace

TEST(ObstacleModel, SonarOnlyObstacleGivesOneSonarTrack)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.05);
  for (int i = 0; i < 20; ++i) {
    const uint64_t t = kT0 + i * 50 * kMs;
    const om::Measurement z = sonar(1.0 + n(rng), 0.2 + n(rng), p);
    m.add_all(t, {&z, 1});
    m.update(t);
  }
  ASSERT_EQ(m.tracks().size(), 1u);
  const auto& t = m.tracks()[0];
  EXPECT_NEAR(t.position().x(), 1.0, 0.1);
  EXPECT_NEAR(t.position().y(), 0.2, 0.1);
  EXPECT_EQ(t.sources(m.latest_ns(), p), om::Source::sonar);
  EXPECT_LT(t.position_covariance()(0, 0), 0.04);
}

TEST(ObstacleModel, VisionOnlyObstacleGivesOneVisionTrack)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 0.08);
  for (int i = 0; i < 30; ++i) {
    const uint64_t t = kT0 + i * 33 * kMs;
    const om::Measurement z = om::vision_measurement({2.0 + n(rng), -0.5 + n(rng) * 0.3}, p);
    m.add_all(t, {&z, 1});
    m.update(t);
  }
  ASSERT_EQ(m.tracks().size(), 1u);
  EXPECT_NEAR(m.tracks()[0].position().x(), 2.0, 0.1);
  EXPECT_NEAR(m.tracks()[0].position().y(), -0.5, 0.1);
  EXPECT_EQ(m.tracks()[0].sources(m.latest_ns(), p), om::Source::vision);
}

TEST(ObstacleModel, ObstacleSeenBySonarAndVisionGivesOneTrackWithBothSources)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  for (int i = 0; i < 30; ++i) {
    const uint64_t t = kT0 + i * 20 * kMs;
    // Sonar sees the front face, vision the foot point: 10-20 cm apart.
    const om::Measurement z = (i % 2) ? sonar(0.9, 0.1, p) : om::vision_measurement({1.05, 0.0}, p);
    m.add_all(t, {&z, 1});
    m.update(t);
  }
  ASSERT_EQ(m.tracks().size(), 1u);
  EXPECT_EQ(m.tracks()[0].sources(m.latest_ns(), p), om::Source::sonar | om::Source::vision);
  EXPECT_NEAR(m.tracks()[0].position().x(), 0.97, 0.1);
}

TEST(ObstacleModel, TwoRobotsInOneImageStayTwoTracks)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  for (int i = 0; i < 10; ++i) {
    const uint64_t t = kT0 + i * 33 * kMs;
    const om::Measurement z[2] = {om::vision_measurement({2.0, 0.0}, p), om::vision_measurement({2.0, 0.45}, p)};
    m.add_all(t, z);
    m.update(t);
  }
  ASSERT_EQ(m.tracks().size(), 2u);
  EXPECT_NE(m.tracks()[0].id, m.tracks()[1].id);
}

TEST(ObstacleModel, TracksCloserThanTheMergeDistanceBecomeOne)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  const om::Measurement z[2] = {sonar(1.0, 0.0, p), om::vision_measurement({1.0, 0.2}, p)};
  m.add_all(kT0, z);  // forced into two tracks
  ASSERT_EQ(m.tracks().size(), 2u);
  m.update(kT0);
  ASSERT_EQ(m.tracks().size(), 1u);
  EXPECT_EQ(m.tracks()[0].sources(kT0, p), om::Source::sonar | om::Source::vision);
  EXPECT_GT(m.tracks()[0].position().y(), 0.0);
  EXPECT_LT(m.tracks()[0].position().y(), 0.2);
}

TEST(ObstacleModel, UnseenTracksAreForgotten)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  const om::Measurement z = om::vision_measurement({1.5, 0.0}, p);
  for (int i = 0; i < 30; ++i) m.add(kT0 + i * 33 * kMs, z);  // seen for a second
  const uint64_t last = kT0 + 29 * 33 * kMs;
  m.update(last + 1900 * kMs);
  EXPECT_EQ(m.tracks().size(), 1u);
  m.update(last + 2100 * kMs);
  EXPECT_TRUE(m.tracks().empty());
}

TEST(ObstacleModel, OdometryMovesTracksOppositeToTheRobot)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  m.odometry({10.0, 5.0, 0.0});  // first pose: the reference
  m.add(kT0, om::vision_measurement({1.0, 0.0}, p));
  m.odometry({10.3, 5.0, 0.0});  // walked 0.3 m forward
  EXPECT_NEAR(m.tracks()[0].position().x(), 0.7, 1e-9);
  EXPECT_NEAR(m.tracks()[0].position().y(), 0.0, 1e-9);
  m.odometry({10.3, 5.0, M_PI / 2});  // turned left 90 deg: the obstacle is now on the right
  EXPECT_NEAR(m.tracks()[0].position().x(), 0.0, 1e-9);
  EXPECT_NEAR(m.tracks()[0].position().y(), -0.7, 1e-9);
}

TEST(ObstacleModel, VelocityIsKnownForAMovingObstacleAfterEnoughUpdates)
{
  om::Params p = yaml_params();
  om::ObstacleModel m(p);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.03);
  for (int i = 0; i <= 45; ++i) {  // 1.5 s at 30 Hz, walking towards us at 0.3 m/s
    const uint64_t t = kT0 + i * 33 * kMs;
    m.add(t, om::vision_measurement({2.0 - 0.3 * i * 0.033 + n(rng), 0.3 + n(rng)}, p));
    m.update(t);
    if (i == 2) {
      ASSERT_EQ(m.tracks().size(), 1u);
      EXPECT_FALSE(m.tracks()[0].velocity_valid(p));
    }
  }
  ASSERT_EQ(m.tracks().size(), 1u);
  const auto& t = m.tracks()[0];
  EXPECT_TRUE(t.velocity_valid(p));
  EXPECT_NEAR(t.velocity().x(), -0.3, 0.1);
  EXPECT_NEAR(t.velocity().y(), 0.0, 0.1);
}

TEST(BumperContact, APressOfTwoFramesGivesAnObstacleInFrontOfThatFoot)
{
  om::Params p = yaml_params();
  om::BumperContact b(p);
  std::array<om::Measurement, 2> out;
  EXPECT_EQ(b.update(0, 0, 0, 0, out), 0);
  EXPECT_EQ(b.update(1, 0, 0, 0, out), 0);  // one frame: debounced
  ASSERT_EQ(b.update(0, 1, 0, 0, out), 1);  // left foot, either bumper
  EXPECT_NEAR(out[0].position.x(), p.bumper_x_m, 1e-12);
  EXPECT_NEAR(out[0].position.y(), p.bumper_y_m, 1e-12);
  EXPECT_EQ(out[0].source, om::Source::bumper);
  EXPECT_EQ(b.update(0, 0, 0, 0, out), 0);
  b.update(0, 0, 1, 0, out);
  ASSERT_EQ(b.update(0, 0, 0, 1, out), 1);  // right foot
  EXPECT_NEAR(out[0].position.y(), -p.bumper_y_m, 1e-12);

  // Through the model: one bumper track in front of the right foot.
  om::ObstacleModel m(p);
  for (int i = 0; i < 5; ++i) {
    const int n = b.update(0, 0, 1, 1, out);
    for (int k = 0; k < n; ++k) m.add(kT0 + i * 12 * kMs, out[static_cast<size_t>(k)]);
  }
  m.update(kT0 + 60 * kMs);
  ASSERT_EQ(m.tracks().size(), 1u);
  EXPECT_NEAR(m.tracks()[0].position().x(), p.bumper_x_m, 0.02);
  EXPECT_NEAR(m.tracks()[0].position().y(), -p.bumper_y_m, 0.02);
  EXPECT_EQ(m.tracks()[0].sources(m.latest_ns(), p), om::Source::bumper);
}

namespace {

// Runs `frames` LoLA cycles with a fixed command; measured = command + offset (after the delay).
int run_arm(om::ArmContact& a, int frames, double cmd, double l_offset, double r_offset, double stiffness,
            std::array<om::Measurement, 2>& out, uint64_t& t)
{
  int last = 0;
  for (int i = 0; i < frames; ++i) {
    a.command(t, cmd, cmd, stiffness, stiffness);
    last = a.update(t, cmd + l_offset, cmd + r_offset, out);
    t += 12 * kMs;
  }
  return last;
}

}  // namespace

TEST(ArmContact, ArmPushedBackGivesAnObstacleInFrontOfThatShoulder)
{
  om::Params p = yaml_params();
  om::ArmContact a(p);
  std::array<om::Measurement, 2> out;
  uint64_t t = kT0;
  EXPECT_EQ(run_arm(a, 20, 1.5, 0.0, 0.0, 0.8, out, t), 0);   // following the command
  EXPECT_EQ(run_arm(a, 20, 1.5, 0.35, 0.0, 0.8, out, t), 1);  // left arm held back
  EXPECT_GT(out[0].position.x(), 0);
  EXPECT_GT(out[0].position.y(), 0);
  EXPECT_EQ(out[0].source, om::Source::arm);
  EXPECT_EQ(run_arm(a, 20, 1.5, 0.0, -0.35, 0.8, out, t), 1);  // right arm pushed forward
  EXPECT_LT(out[0].position.x(), 0);
  EXPECT_LT(out[0].position.y(), 0);
}

TEST(ArmContact, ArmFollowingAMovingCommandWithTheJointDelayIsNoContact)
{
  om::Params p = yaml_params();
  om::ArmContact a(p);
  std::array<om::Measurement, 2> out;
  uint64_t t = kT0;
  // An arm swing: the command moves 0.05 rad a cycle, the joint is 3 cycles (36 ms) behind.
  std::vector<double> cmd;
  for (int i = 0; i < 100; ++i) cmd.push_back(1.5 + 0.4 * std::sin(i * 0.12));
  int contacts = 0;
  for (int i = 0; i < 100; ++i) {
    a.command(t, cmd[static_cast<size_t>(i)], cmd[static_cast<size_t>(i)], 0.8, 0.8);
    const double measured = cmd[static_cast<size_t>(std::max(0, i - 3))];
    contacts += a.update(t, measured, measured, out);
    t += 12 * kMs;
  }
  EXPECT_EQ(contacts, 0);
  EXPECT_LT(std::abs(a.mean_error(0)), 0.05);
}

TEST(ArmContact, LimpArmOrNoCommandIsNeverContact)
{
  om::Params p = yaml_params();
  om::ArmContact a(p);
  std::array<om::Measurement, 2> out;
  uint64_t t = kT0;
  EXPECT_EQ(run_arm(a, 20, 1.5, 0.5, 0.5, 0.0, out, t), 0);  // stiffness 0
  om::ArmContact b(p);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(b.update(kT0 + i * 12 * kMs, 2.0, 2.0, out), 0);  // no command at all
  // Commands stopped 0.5 s ago: stale.
  om::ArmContact c(p);
  t = kT0;
  run_arm(c, 10, 1.5, 0.0, 0.0, 0.8, out, t);
  int n = 0;
  for (int i = 0; i < 20; ++i) n += c.update(t + 500 * kMs + i * 12 * kMs, 2.0, 2.0, out);
  EXPECT_EQ(n, 0);
}

TEST(Params, OutOfRangeValuesNameTheParameter)
{
  om::Params p = yaml_params();
  p.association_distance_m = 0;  // below its limit (> 0)
  try {
    om::ObstacleModel m(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("association_distance_m"), std::string::npos);
  }
}
