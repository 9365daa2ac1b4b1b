// Pieces of the sim process without DDS: odometry drift, scenario time, the LoLA hook.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/app/sim_node.hpp"

using namespace naostack;
using namespace naostack::sim;

TEST(SimOdometry, DriftScalesMotionAndBendsTheHeading)
{
  OdometryDrift d{};  // only the two drifts this case checks, the others zero
  d.scale_x = 0.05;
  d.theta_per_m = 0.02;
  DriftingOdometry odo(d);
  // Walk 1 m straight along field y (heading pi/2) in 100 steps.
  for (int i = 0; i <= 100; ++i) odo.update({1.0, 0.01 * i, 1.5707963});
  // Odometry starts at the origin in the robot's own frame: forward is x.
  EXPECT_NEAR(std::hypot(odo.pose().x, odo.pose().y), 1.05, 1e-3);
  EXPECT_NEAR(odo.pose().theta, 0.02, 1e-9);
  // No drift: odometry is the true motion.
  DriftingOdometry exact({});
  exact.update({0, 0, 0});
  exact.update({0.3, 0.1, 0.2});
  EXPECT_NEAR(exact.pose().x, 0.3, 1e-12);
  EXPECT_NEAR(exact.pose().y, 0.1, 1e-12);
  EXPECT_NEAR(exact.pose().theta, 0.2, 1e-12);
}

TEST(SimOdometry, ScenarioTimeLoops)
{
  Scenario s;
  s.duration_s = 10;
  EXPECT_NEAR(scenario_time(s, 1'000'000'000, 4'500'000'000, true), 3.5, 1e-9);
  EXPECT_NEAR(scenario_time(s, 1'000'000'000, 13'500'000'000, true), 2.5, 1e-9);
  EXPECT_NEAR(scenario_time(s, 1'000'000'000, 13'500'000'000, false), 12.5, 1e-9);
  EXPECT_EQ(scenario_time(s, 5, 1, true), 0.0);
}

TEST(SimLola, HookFeedsSonarImuAndHeadFromTheWorld)
{
  const Scenario s = parse_scenario(R"(
name: t
seed: 3
robot:
  path: [{t: 0, x: 0, y: 0, theta: 0}, {t: 10, x: 2, y: 0, theta: 0}]
  head: {yaw_amplitude_rad: 0.5, yaw_period_s: 4, pitch_rad: 0.1}
  sway_rad: 0.05
robots: [{id: 1, path: [{t: 0, x: 1.5, y: 0.0}]}]
)",
                                    "inline");
  World w(s);
  WorldLola hook(w, 1'000'000'000, false, sim_sonar(naostack::runtime::config_dir()));
  lola_sim::JointState joints;
  // The arms where the LoLA simulator starts them (hanging): the sonar hears them where they are.
  for (size_t i = 0; i < joints.position_rad.size(); ++i) joints.position_rad[i] = geometry::standing_joint_angles()[i];
  lola_sim::SensorValues out;
  hook.update(1'000'000'000 + 1'125'000'000, joints, out);  // t = 1.125 s
  WorldState st;
  w.at(1.125, st);
  EXPECT_FLOAT_EQ(out.position_rad[geometry::HeadYaw], st.joints[geometry::HeadYaw]);
  EXPECT_FLOAT_EQ(out.position_rad[geometry::HeadPitch], 0.1f);
  EXPECT_FLOAT_EQ(out.position_rad[geometry::RKneePitch], st.joints[geometry::RKneePitch]);
  // A camera matrix from the reported joints is the one the images are rendered with.
  geometry::JointAngles reported{};
  for (size_t i = 0; i < reported.size(); ++i) reported[i] = out.position_rad[i];
  const auto from_sensors =
      geometry::camera_matrix(geometry::CameraId::Upper, reported, out.angles_rad[0], out.angles_rad[1]);
  EXPECT_TRUE(from_sensors.camera_to_ground.matrix()
                  .isApprox(w.camera_matrix(st, geometry::CameraId::Upper).camera_to_ground.matrix(), 1e-5));
  EXPECT_NEAR(out.angles_rad[0], st.torso_angle_x, 1e-6);
  EXPECT_NE(out.angles_rad[0], 0.0f);  // walking: the torso sways
  // Gravity in the torso frame: magnitude g, mostly -z, tilted by the sway.
  const double g = std::hypot(out.accelerometer_mps2[0], out.accelerometer_mps2[1], out.accelerometer_mps2[2]);
  EXPECT_NEAR(g, 9.81, 1e-4);
  EXPECT_NEAR(out.accelerometer_mps2[1], -9.81 * std::sin(st.torso_angle_x), 1e-3);
  // The robot walked 0.225 m towards the obstacle at 1.5 m: echo at 1.5 - 0.225 - 0.15 - 0.05.
  EXPECT_NEAR(out.sonar_m[0], 1.5 - 0.225 - World::kRobotRadius - 0.0507, 0.05);
  EXPECT_NEAR(out.sonar_m[1], out.sonar_m[0], 0.06);
}

TEST(SimLola, SonarHoldsEachMeasurementAndHearsTheArmsWhereTheJointModelHasThem)
{
  const Scenario s = parse_scenario(R"(
name: t
seed: 4
robot:
  path: [{t: 0, x: 0, y: 0, theta: 0}]
robots: [{id: 1, path: [{t: 0, x: 1.0, y: 0.0}]}]
)",
                                    "inline");
  World w(s);
  SonarConfig cfg = sim_sonar(naostack::runtime::config_dir());
  ASSERT_GT(cfg.update_frames, 1);
  ASSERT_GT(cfg.arm_probability, 0.5);
  WorldLola hook(w, 0, false, cfg);
  lola_sim::JointState joints;
  for (size_t i = 0; i < joints.position_rad.size(); ++i) joints.position_rad[i] = geometry::standing_joint_angles()[i];
  lola_sim::SensorValues out;
  auto run = [&](int measurements, int& arm_echoes) {
    arm_echoes = 0;
    for (int m = 0; m < measurements; ++m) {
      std::array<float, 2> first{};
      for (int f = 0; f < cfg.update_frames; ++f) {
        hook.update(static_cast<uint64_t>(m * cfg.update_frames + f + 1) * 12'000'000ull, joints, out);
        if (f == 0) first = out.sonar_m;
        EXPECT_EQ(out.sonar_m, first);  // LoLA repeats the measurement between updates
      }
      arm_echoes += out.sonar_m[0] < 0.3f;
    }
  };
  int arm = 0;
  run(40, arm);
  EXPECT_EQ(arm, 0);  // hanging arms are out of the cones
  // The client holds the arms in front (shoulder pitch 0.3 rad): most measurements are the arm.
  joints.position_rad[geometry::LShoulderPitch] = joints.position_rad[geometry::RShoulderPitch] = 0.3f;
  run(40, arm);
  EXPECT_GT(arm, 24);
  EXPECT_LT(arm, 40);
}
