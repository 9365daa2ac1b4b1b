// Unit tests of the health library (services/health/health.hpp): the aggregator. No DDS, real files.
#include <gtest/gtest.h>

#include <cmath>

#include "test/unit/health/health_test_support.hpp"

using namespace naostack::health;
using namespace naostack::health::test;

TEST(HealthAggregator, CopiesBatteryTemperaturesAndIdentity)
{
  HealthAggregator a(config());
  auto s = frame(1000 * kMs);
  s.temperature_c()[nao::JOINT_COUNT - 3] = 61.f;  // RWristYaw hottest
  s.battery_status(128.f);                         // charging bit
  a.on_sensors(s, 1000 * kMs);
  SystemSample sys;
  sys.cpu_temperature_c = 55.f;
  sys.load_1min = 1.5f;
  sys.memory_used_mb = 800;
  sys.memory_total_mb = 3800;
  a.set_system(sys);
  nao::RobotHealth h;
  a.make(h, 1100 * kMs, 12.5);
  // No nao/identity yet: no numbers, revision 0.
  EXPECT_EQ(h.player_number(), 0);
  EXPECT_EQ(h.team_number(), 0);
  EXPECT_EQ(h.identity_revision(), 0u);
  a.set_identity({5, 3, true, 2, "request 7 from laptop"});
  a.make(h, 1100 * kMs, 12.5);
  EXPECT_EQ(h.robot_name().to_string(), "nao21");
  EXPECT_EQ(h.player_number(), 3);
  EXPECT_EQ(h.team_number(), 5);
  EXPECT_TRUE(h.goalkeeper());
  EXPECT_EQ(h.identity_revision(), 2u);
  EXPECT_FLOAT_EQ(h.battery_charge(), 0.8f);
  EXPECT_FLOAT_EQ(h.battery_current_a(), -1.2f);
  EXPECT_FLOAT_EQ(h.battery_temperature_c(), 31.f);
  EXPECT_TRUE(h.battery_charging());
  EXPECT_EQ(h.hottest_joint(), nao::JOINT_COUNT - 3);
  EXPECT_FLOAT_EQ(h.joint_temperature_c()[0], 30.f);
  EXPECT_FLOAT_EQ(h.cpu_temperature_c(), 55.f);
  EXPECT_FLOAT_EQ(h.load_1min(), 1.5f);
  EXPECT_FLOAT_EQ(h.memory_total_mb(), 3800.f);
  EXPECT_EQ(h.software_version().to_string(), "abc123");
  EXPECT_EQ(h.config_hash().to_string(), "0123456789abcdef");
  EXPECT_FLOAT_EQ(h.uptime_s(), 12.5f);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_TRUE(h.warning_names().empty());
}

TEST(HealthAggregator, WarnsWithBitsAndNamesFromThresholds)
{
  auto cfg = config();
  HealthAggregator a(cfg);
  auto s = frame(1000 * kMs);
  s.battery_charge(0.1f);
  s.temperature_c()[4] = 80.f;
  a.on_sensors(s, 1000 * kMs);
  SystemSample sys;
  sys.cpu_temperature_c = 90.f;
  a.set_system(sys);
  a.on_service_status(service("hal_nao", "nao/sensors", true, 60.f), 1000 * kMs);
  nao::LoggerStatus l;
  l.buffer_bytes(1000);
  l.buffer_used_bytes(950);
  a.on_logger_status(l, 1000 * kMs);
  nao::RobotHealth h;
  a.make(h, 1100 * kMs, 1);
  const uint32_t want =
      nao::WARN_BATTERY_LOW | nao::WARN_JOINT_HOT | nao::WARN_CPU_HOT | nao::WARN_FRAME_RATE_LOW | nao::WARN_LOGGER;
  EXPECT_EQ(h.warnings(), want);
  EXPECT_TRUE(has_name(h, "battery_low"));
  EXPECT_TRUE(has_name(h, "joint_hot"));
  EXPECT_TRUE(has_name(h, "cpu_hot"));
  EXPECT_TRUE(has_name(h, "frame_rate_low"));
  EXPECT_TRUE(has_name(h, "logger"));
  EXPECT_EQ(h.warning_names().size(), 5u);
  EXPECT_FLOAT_EQ(h.logger_fill(), 0.95f);
  EXPECT_EQ(h.hottest_joint(), 4);

  // A low battery that is charging is not a warning; a subscribed (not published) topic at a
  // low rate is not either.
  s.battery_status(128.f);
  a.on_sensors(s, 1200 * kMs);
  a.on_service_status(service("hal_nao", "nao/sensors", true, 83.f), 1200 * kMs);
  a.on_service_status(service("us_obstacles", "nao/sensors", false, 10.f), 1200 * kMs);
  a.make(h, 1300 * kMs, 1);
  EXPECT_FALSE(h.warnings() & nao::WARN_BATTERY_LOW);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
}

TEST(HealthAggregator, NoSensorsBeforeTheFirstFrameAndWhenStale)
{
  HealthAggregator a(config());
  nao::RobotHealth h;
  a.make(h, 10 * kMs, 0);
  EXPECT_EQ(h.warnings(), nao::WARN_NO_SENSORS);
  EXPECT_TRUE(std::isnan(h.battery_charge()));
  EXPECT_TRUE(std::isnan(h.joint_temperature_c()[0]));
  EXPECT_EQ(h.hottest_joint(), 255);
  EXPECT_TRUE(has_name(h, "no_sensors"));
  a.on_sensors(frame(20 * kMs), 20 * kMs);
  a.make(h, 500 * kMs, 0);
  EXPECT_EQ(h.warnings(), 0u);
  a.make(h, 1500 * kMs, 0);  // 1.48 s after the last frame, timeout 1 s
  EXPECT_EQ(h.warnings(), nao::WARN_NO_SENSORS);
  EXPECT_FLOAT_EQ(h.battery_charge(), 0.8f);  // last known value is still shown
}

TEST(HealthAggregator, NaNTemperaturesNeitherWarnNorWinHottest)
{
  HealthAggregator a(config());
  auto s = frame(1);
  for (auto& t : s.temperature_c()) t = NAN;
  s.temperature_c()[7] = 40.f;
  s.battery_charge(NAN);
  a.on_sensors(s, 1);
  nao::RobotHealth h;
  a.make(h, 2, 0);
  EXPECT_EQ(h.hottest_joint(), 7);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_TRUE(std::isnan(h.battery_charge()));
}

TEST(HealthAggregator, FoldsServiceCountersAndDropsSilentServices)
{
  HealthAggregator a(config());
  a.on_sensors(frame(1), 1);
  a.on_service_status(service("hal_nao", "nao/sensors", true, 83.f), 1000 * kMs);
  a.on_service_status(service("field_boundary", "nao/field_boundary", true, 30.f), 2000 * kMs);
  nao::RobotHealth h;
  a.make(h, 2100 * kMs, 0);
  ASSERT_EQ(h.topics().size(), 2u);
  EXPECT_EQ(h.topics()[0].topic().to_string(), "field_boundary:nao/field_boundary");
  EXPECT_FLOAT_EQ(h.topics()[0].rate_hz(), 30.f);
  EXPECT_EQ(h.topics()[1].topic().to_string(), "hal_nao:nao/sensors");
  EXPECT_FLOAT_EQ(h.topics()[1].handler_mean_us(), 12.5f);
  a.make(h, 4500 * kMs, 0);  // hal_nao silent for 3.5 s
  ASSERT_EQ(h.topics().size(), 1u);
  EXPECT_EQ(h.topics()[0].topic().to_string(), "field_boundary:nao/field_boundary");
}

TEST(HealthAggregator, TopicListIsBoundedAt64)
{
  HealthAggregator a(config());
  for (int s = 0; s < 10; ++s) {
    nao::ServiceStatus st;
    st.service("svc" + std::to_string(s));
    for (int t = 0; t < 10; ++t) {
      nao::TopicStats ts;
      ts.topic("topic/" + std::to_string(t));
      st.topics().push_back(ts);
    }
    a.on_service_status(st, 1);
  }
  nao::RobotHealth h;
  a.make(h, 2, 0);
  EXPECT_EQ(h.topics().size(), 64u);
}

TEST(HealthAggregator, LostFramesWithinTheWindowWarnAndAgeOut)
{
  HealthAggregator a(config());  // max 5 within 10 s
  a.on_sensors(frame(1), 1);
  nao::HalStatus hs;
  nao::RobotHealth h;
  uint64_t t = 0;
  for (int i = 0; i < 5; ++i) {
    hs.lost_frames(i);  // one a second: 4 within the window
    a.on_hal_status(hs, t += 1000 * kMs);
  }
  a.on_sensors(frame(t), t);
  a.make(h, t, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_LOST_FRAMES);
  hs.lost_frames(20);
  a.on_hal_status(hs, t += 1000 * kMs);
  a.on_sensors(frame(t), t);
  a.make(h, t, 0);
  EXPECT_TRUE(h.warnings() & nao::WARN_LOST_FRAMES);
  EXPECT_EQ(h.lost_frames(), 20u);
  for (int i = 0; i < 12; ++i) a.on_hal_status(hs, t += 1000 * kMs);  // no new losses
  a.on_sensors(frame(t), t);
  a.make(h, t, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_LOST_FRAMES);
  hs.body_disconnects(1);  // one disconnect is always worth a warning
  a.on_hal_status(hs, t += 1000 * kMs);
  a.make(h, t, 0);
  EXPECT_TRUE(h.warnings() & nao::WARN_LOST_FRAMES);
  EXPECT_EQ(h.body_disconnects(), 1u);
}

nao::CameraStatus cameras(uint64_t dropped_upper, uint64_t dropped_lower, bool lower_streaming = true,
                          bool lower_enabled = true)
{
  nao::CameraStatus s;
  nao::CameraState up, lo;
  up.camera(0);
  up.enabled(true);
  up.streaming(true);
  up.dropped(dropped_upper);
  lo.camera(1);
  lo.enabled(lower_enabled);
  lo.streaming(lower_enabled && lower_streaming);
  lo.dropped(dropped_lower);
  s.cameras().push_back(up);
  s.cameras().push_back(lo);
  return s;
}

TEST(HealthAggregator, CameraDropsWithinTheWindowWarnAndAgeOut)
{
  HealthAggregator a(config());  // at most 3 camera drops within 10 s
  nao::RobotHealth h;
  a.make(h, 1, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_CAMERA) << "no camera node: nothing to warn about";
  EXPECT_EQ(h.cameras_enabled(), 0);
  uint64_t t = 0;
  for (int i = 0; i < 4; ++i) a.on_camera_status(cameras(i, 0), t += 1000 * kMs);  // 3 within the window
  a.make(h, t, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.camera_dropped(), 3u);
  EXPECT_EQ(h.cameras_enabled(), 2);
  EXPECT_EQ(h.cameras_streaming(), 2);
  a.on_camera_status(cameras(3, 2), t += 1000 * kMs);  // both cameras together: 5 within the window
  a.make(h, t, 0);
  EXPECT_TRUE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.camera_dropped(), 5u);
  for (int i = 0; i < 12; ++i) a.on_camera_status(cameras(3, 2), t += 1000 * kMs);  // no new drops
  a.make(h, t, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_CAMERA);
  // The camera node restarted: its counters begin again, and what it lost before is not new.
  a.on_camera_status(cameras(1, 0), t += 1000 * kMs);
  a.make(h, t, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.camera_dropped(), 1u);
  bool named = false;
  a.on_camera_status(cameras(9, 0), t += 1000 * kMs);
  a.make(h, t, 0);
  for (const auto& n : h.warning_names()) named = named || n.to_string() == "camera";
  EXPECT_TRUE(named);
}

TEST(HealthAggregator, CameraNotStreamingOrSilentWarns)
{
  HealthAggregator a(config());
  nao::RobotHealth h;
  a.on_camera_status(cameras(0, 0, false), 1000 * kMs);  // lower enabled, not streaming
  a.make(h, 1000 * kMs, 0);
  EXPECT_TRUE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.cameras_enabled(), 2);
  EXPECT_EQ(h.cameras_streaming(), 1);
  a.on_camera_status(cameras(0, 0, false, false), 2000 * kMs);  // lower disabled: nothing missing
  a.make(h, 2000 * kMs, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.cameras_enabled(), 1);
  EXPECT_EQ(h.cameras_streaming(), 1);
  a.make(h, 5500 * kMs, 0);  // silent for longer than status_timeout_s (3 s): the camera node is gone
  EXPECT_TRUE(h.warnings() & nao::WARN_CAMERA);
  EXPECT_EQ(h.cameras_enabled(), 0);
  EXPECT_EQ(h.cameras_streaming(), 0);
}

TEST(HealthAggregator, CountsFallsFromTorsoAngles)
{
  HealthAggregator a(config());
  uint64_t t = 0;
  for (int i = 0; i < 100; ++i) {
    auto s = frame(t += 12 * kMs);
    s.angles_rad()[1] = 1.5f;
    a.on_sensors(s, t);
  }
  nao::RobotHealth h;
  a.make(h, t, 0);
  EXPECT_EQ(h.falls(), 1u);
  EXPECT_TRUE(h.warnings() & nao::WARN_FALLEN);
  for (int i = 0; i < 10; ++i) {
    t += 12 * kMs;
    a.on_sensors(frame(t), t);
  }
  a.make(h, t, 0);
  EXPECT_EQ(h.falls(), 1u);
  EXPECT_FALSE(h.warnings() & nao::WARN_FALLEN);
}

TEST(HealthAggregator, RejectsMismatchedRateLists)
{
  auto c = config();
  c.thresholds.rate_min_hz = {};
  EXPECT_THROW(HealthAggregator{c}, std::invalid_argument);
}

TEST(HealthAggregator, FieldColorNotConfidentOrSilentWarns)
{
  HealthAggregator a(config());
  nao::RobotHealth h;
  a.make(h, 500 * kMs, 0);  // no field_color node: nothing to judge
  EXPECT_FALSE(h.warnings() & nao::WARN_FIELD_COLOR);
  EXPECT_TRUE(std::isnan(h.field_color_confidence()[0]));
  nao::FieldColor m;
  m.camera(0);
  m.field(true);
  m.confidence(0.2f);
  m.confident(false);
  m.boundary_valid_share(0.1f);
  a.on_field_color(m, 1000 * kMs);
  m.camera(1);
  m.confidence(0.9f);
  m.confident(true);
  m.boundary_valid_share(1.0f);
  a.on_field_color(m, 1000 * kMs);
  a.make(h, 1000 * kMs, 0);
  EXPECT_TRUE(h.warnings() & nao::WARN_FIELD_COLOR);  // the upper camera's model is not confident
  EXPECT_FLOAT_EQ(h.field_color_confidence()[0], 0.2f);
  EXPECT_FLOAT_EQ(h.field_color_confidence()[1], 0.9f);
  EXPECT_FLOAT_EQ(h.boundary_valid_share()[0], 0.1f);
  bool named = false;
  for (const auto& w : h.warning_names()) named = named || w == "field_color";
  EXPECT_TRUE(named);
  m.camera(0);
  a.on_field_color(m, 2000 * kMs);  // now confident as well
  m.camera(1);
  a.on_field_color(m, 2000 * kMs);
  a.make(h, 2000 * kMs, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_FIELD_COLOR);
  a.make(h, 5500 * kMs, 0);  // silent for longer than status_timeout_s: the model is gone
  EXPECT_TRUE(h.warnings() & nao::WARN_FIELD_COLOR);
  EXPECT_TRUE(std::isnan(h.field_color_confidence()[1]));
}

TEST(HealthAggregator, CameraRateLowOnlyForTheRobotNotForFramesTheSimulatorCouldNotRender)
{
  // The sim's camera at 18 Hz (rate minimum 25 Hz) because 12 periods a second were not
  // rendered: the simulator's load, no frame_rate_low. The same 18 Hz from a real camera (no
  // not_rendered): frame_rate_low.
  auto cfg = config();
  cfg.thresholds.rate_topics = {"nao/sensors", "nao/camera/upper", "nao/camera/lower"};
  cfg.thresholds.rate_min_hz = {75.0, 25.0, 25.0};
  HealthAggregator a(cfg);
  nao::RobotHealth h;
  auto sim_cameras = [](uint64_t not_rendered) {
    nao::CameraStatus s = cameras(0, 0);
    for (auto& c : s.cameras()) c.not_rendered(not_rendered);
    return s;
  };
  uint64_t t = 1000 * kMs;
  auto feed = [&](float rate, uint64_t not_rendered) {
    a.on_camera_status(sim_cameras(not_rendered), t);
    nao::ServiceStatus sim = service("sim", "nao/camera/upper", true, rate);
    sim.topics().push_back(sim.topics()[0]);
    sim.topics()[1].topic("nao/camera/lower");
    a.on_service_status(sim, t);
    a.on_sensors(frame(t), t);
    a.on_service_status(service("hal_nao", "nao/sensors", true, 83.f), t);
    a.make(h, t, 1);
    t += 1000 * kMs;
  };
  feed(30.f, 0);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
  feed(18.f, 12);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW) << "the simulator's lag is not the robot's frame rate";
  feed(18.f, 24);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
  // Rendering kept up, the camera still slow: the robot's problem, once the period before (its
  // rate window may lag the camera status by up to a period) is over too.
  feed(18.f, 24);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
  feed(18.f, 24);
  EXPECT_TRUE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
  feed(30.f, 24);
  EXPECT_FALSE(h.warnings() & nao::WARN_FRAME_RATE_LOW);
}
