// Unit tests of the health library (services/health/health.hpp): no DDS, real files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "services/health/health.hpp"
#include "test/support/process.hpp"

using namespace naostack::health;
namespace fs = std::filesystem;

using naostack::test::TempDir;

namespace {

constexpr uint64_t kMs = 1000000ull;

HealthConfig config()
{
  HealthConfig c;
  c.robot_name = "nao21";
  c.player_number = 3;
  c.team_number = 5;
  c.software_version = "abc123";
  c.config_hash = "0123456789abcdef";
  c.thresholds.rate_topics = {"nao/sensors"};
  c.thresholds.rate_min_hz = {75.0};
  return c;
}

nao::SensorFrame frame(uint64_t stamp_ns)
{
  nao::SensorFrame s;
  s.header().stamp_ns(stamp_ns);
  s.battery_charge(0.8f);
  s.battery_current_a(-1.2f);
  s.battery_status(0.f);
  s.battery_temperature_c(31.f);
  for (size_t j = 0; j < nao::JOINT_COUNT; ++j) s.temperature_c()[j] = 30.f + static_cast<float>(j) * 0.1f;
  return s;
}

nao::ServiceStatus service(const std::string& name, const std::string& topic, bool output, float rate)
{
  nao::ServiceStatus s;
  s.service(name);
  s.robot("nao21");
  nao::TopicStats t;
  t.topic(topic);
  t.output(output);
  t.rate_hz(rate);
  t.count(100);
  t.handler_mean_us(12.5f);
  t.handler_max_us(40.f);
  s.topics().push_back(t);
  return s;
}

bool has_name(const nao::RobotHealth& h, const std::string& name)
{
  for (const auto& n : h.warning_names()) {
    if (n.to_string() == name) return true;
  }
  return false;
}

}  // namespace

TEST(FallDetector, CountsOneFallPerLyingPhaseAfterTheHoldTime)
{
  FallDetector d({0.8, 0.35, 0.3});
  uint64_t t = 0;
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(d.update(0.1f, 0.05f, t += 12 * kMs));
  // Tilted for 0.2 s: not yet a fall (a lean while kicking).
  for (int i = 0; i < 16; ++i) EXPECT_FALSE(d.update(0.0f, 1.2f, t += 12 * kMs));
  EXPECT_EQ(d.falls(), 0u);
  bool counted = false;
  for (int i = 0; i < 20; ++i) counted |= d.update(0.0f, 1.5f, t += 12 * kMs);
  EXPECT_TRUE(counted);
  EXPECT_TRUE(d.fallen());
  EXPECT_EQ(d.falls(), 1u);
  // Still lying, and half-way up (between the thresholds): no second count.
  for (int i = 0; i < 100; ++i) d.update(-1.4f, 0.0f, t += 12 * kMs);
  for (int i = 0; i < 100; ++i) d.update(0.5f, 0.0f, t += 12 * kMs);
  EXPECT_EQ(d.falls(), 1u);
  EXPECT_TRUE(d.fallen());
  // Up again, then falls sideways: second fall.
  d.update(0.1f, 0.1f, t += 12 * kMs);
  EXPECT_FALSE(d.fallen());
  for (int i = 0; i < 40; ++i) d.update(-1.3f, 0.0f, t += 12 * kMs);
  EXPECT_EQ(d.falls(), 2u);
}

TEST(FallDetector, IgnoresNaNAngles)
{
  FallDetector d;
  uint64_t t = 0;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(d.update(NAN, 1.5f, t += 12 * kMs));
  EXPECT_EQ(d.falls(), 0u);
  EXPECT_FALSE(d.fallen());
}

TEST(SystemParsers, ReadKernelFormats)
{
  EXPECT_FLOAT_EQ(parse_thermal("48250\n", 0.001), 48.25f);
  EXPECT_TRUE(std::isnan(parse_thermal("hot\n", 0.001)));
  EXPECT_TRUE(std::isnan(parse_thermal("", 0.001)));
  EXPECT_TRUE(std::isnan(parse_thermal("48250 x", 0.001)));
  EXPECT_FLOAT_EQ(parse_loadavg("1.25 0.80 0.50 2/345 6789\n"), 1.25f);
  EXPECT_TRUE(std::isnan(parse_loadavg("nan nan")));
  float used = 0, total = 0;
  ASSERT_TRUE(
      parse_meminfo("MemTotal:        4096000 kB\nMemFree:  100 kB\nMemAvailable:    1024000 kB\n", used, total));
  EXPECT_FLOAT_EQ(total, 4000.f);
  EXPECT_FLOAT_EQ(used, 3000.f);
  EXPECT_FALSE(parse_meminfo("MemTotal: 100 kB\n", used, total));
  EXPECT_TRUE(std::isnan(used));
}

TEST(SystemProbe, ReadsConfiguredFilesAndNamesWhatIsMissing)
{
  TempDir d;
  SystemPaths p;
  p.cpu_temperature = d.write("thermal/temp", "61500\n");
  p.loadavg = d.write("loadavg", "0.50 0.40 0.30 1/100 42\n");
  p.meminfo = d.write("meminfo", "MemTotal: 2048 kB\nMemAvailable: 1024 kB\n");
  auto s = read_system(p);
  EXPECT_TRUE(s.error.empty()) << s.error;
  EXPECT_FLOAT_EQ(s.cpu_temperature_c, 61.5f);
  EXPECT_FLOAT_EQ(s.load_1min, 0.5f);
  EXPECT_FLOAT_EQ(s.memory_total_mb, 2.f);
  EXPECT_FLOAT_EQ(s.memory_used_mb, 1.f);

  p.cpu_temperature = (d.path() / "no_such_zone" / "temp").string();
  p.meminfo = d.write("meminfo", "garbage\n");
  s = read_system(p);
  EXPECT_TRUE(std::isnan(s.cpu_temperature_c));
  EXPECT_TRUE(std::isnan(s.memory_used_mb));
  EXPECT_FLOAT_EQ(s.load_1min, 0.5f);
  EXPECT_NE(s.error.find("no_such_zone"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("meminfo"), std::string::npos) << s.error;
}

TEST(ConfigHash, ChangesWithAnyFileAndIsStable)
{
  TempDir d;
  d.write("health.yaml", "a: 1\n");
  d.write("qos/naostack.xml", "<dds/>\n");
  const auto h1 = hash_config_dir(d.path().string());
  EXPECT_EQ(h1.size(), 16u);
  EXPECT_EQ(h1, hash_config_dir(d.path().string()));
  d.write("qos/naostack.xml", "<dds />\n");
  const auto h2 = hash_config_dir(d.path().string());
  EXPECT_NE(h1, h2);
  d.write("extra.yaml", "");
  EXPECT_NE(h2, hash_config_dir(d.path().string()));
}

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
  EXPECT_EQ(h.robot_name().to_string(), "nao21");
  EXPECT_EQ(h.player_number(), 3);
  EXPECT_EQ(h.team_number(), 5);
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

// ---- launcher status (nao/launcher_status folded into RobotHealth) ---------------------------

namespace {

constexpr uint64_t kS = 1000 * kMs;

struct Proc {
  std::string name;
  uint8_t state;
  uint32_t restarts;
};

nao::LauncherStatus launcher(const std::vector<Proc>& procs)
{
  nao::LauncherStatus s;
  s.robot("nao21");
  s.stack("robot");
  bool all = true;
  for (const auto& p : procs) {
    nao::ProcessStatus ps;
    ps.name(p.name);
    ps.state(p.state);
    ps.restarts(p.restarts);
    s.processes().push_back(ps);
    all = all && p.state == nao::PROCESS_READY;
  }
  s.all_ready(all);
  return s;
}

HealthConfig launcher_config(uint32_t restarts_max, double window_s)
{
  auto c = config();
  c.launcher.restarts_max = restarts_max;
  c.launcher.restarts_window_s = window_s;
  c.launcher.timeout_s = 3.0;
  return c;
}

// make() at t with a fresh sensor frame, so only launcher warnings can show.
nao::RobotHealth make_at(HealthAggregator& a, uint64_t t)
{
  a.on_sensors(frame(t), t);
  nao::RobotHealth h;
  a.make(h, t, 0);
  return h;
}

std::vector<std::string> not_ready(const nao::RobotHealth& h)
{
  std::vector<std::string> out;
  for (size_t i = 0; i < h.not_ready().size(); ++i) {
    out.push_back(h.not_ready()[i].to_string() + ":" + std::to_string(h.not_ready_states().at(i)));
  }
  return out;
}

}  // namespace

TEST(LauncherWatch, WithoutALauncherStatusNothingWarnsAndTheAgeIsNaN)
{
  HealthAggregator a(launcher_config(1, 60));
  const auto h = make_at(a, 100 * kS);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_TRUE(h.warning_names().empty());
  EXPECT_TRUE(std::isnan(h.launcher_age_s()));
  EXPECT_EQ(h.restarts(), 0u);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_FLOAT_EQ(h.restarts_window_s(), 60.f);
  EXPECT_TRUE(h.not_ready().empty());
  EXPECT_TRUE(h.not_ready_states().empty());
}

TEST(LauncherWatch, CountsRestartsWithinTheWindowWarnsAboveTheMaxAndAgesThemOut)
{
  HealthAggregator a(launcher_config(2, 60));
  const uint64_t t0 = 1000 * kS;
  // The first status is the baseline: when its 3 restarts happened is not known.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_READY, 3}}), t0);
  auto h = make_at(a, t0);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_NEAR(h.launcher_age_s(), 0.0, 1e-6);

  // perception crashes at 10, 20 and 30 s: in backoff right after each crash.
  for (uint32_t i = 1; i <= 3; ++i) {
    a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_BACKOFF, 3 + i}}),
                         t0 + i * 10 * kS);
    h = make_at(a, t0 + i * 10 * kS + 500 * kMs);
    EXPECT_EQ(h.restarts(), 3 + i);
    EXPECT_EQ(h.restarts_window(), i);
    EXPECT_NEAR(h.launcher_age_s(), 0.5, 1e-3);
    EXPECT_EQ(not_ready(h), std::vector<std::string>{"perception:3"});
    if (i <= 2) {
      EXPECT_EQ(h.warnings(), 0u) << "restart " << i << " is within the allowed 2";
    }
  }
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
  ASSERT_EQ(h.warning_names().size(), 1u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "restarts");

  // perception is back and stays up; the launcher keeps reporting every second.
  uint64_t t = t0 + 30 * kS;
  auto steady = launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_READY, 6}});
  auto run_until = [&](uint64_t end) {
    while (t + kS <= end) {
      t += kS;
      a.on_launcher_status(steady, t);
    }
    return make_at(a, end);
  };
  h = run_until(t0 + 69 * kS);  // the crash at 10 s is 59 s old: still 3
  EXPECT_EQ(h.restarts_window(), 3u);
  EXPECT_TRUE(h.not_ready().empty());
  h = run_until(t0 + 71 * kS);  // 10 s crash gone, 20 and 30 s left: 2, no warning
  EXPECT_EQ(h.restarts_window(), 2u);
  EXPECT_EQ(h.warnings(), 0u);
  h = run_until(t0 + 91 * kS);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_EQ(h.restarts(), 6u) << "the total since the launcher started stays";
}

TEST(LauncherWatch, AFailedProcessWarnsAndEveryProcessNotReadyIsNamedWithItsState)
{
  HealthAggregator a(launcher_config(10, 60));
  const uint64_t t0 = 50 * kS;
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_READY, 0},
                                 {"perception", nao::PROCESS_READY, 4},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0);
  auto h = make_at(a, t0);
  // An optional entry not in this build is not ready, but not a failure.
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"gamecontroller:5"});
  EXPECT_EQ(h.warnings(), 0u);

  // perception reaches the restart limit: FAILED, not restarted again.
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_STARTING, 1},
                                 {"perception", nao::PROCESS_FAILED, 5},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0 + kS);
  h = make_at(a, t0 + kS + 100 * kMs);
  EXPECT_EQ(h.warnings(), nao::WARN_PROCESS_FAILED);
  ASSERT_EQ(h.warning_names().size(), 1u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "process_failed");
  EXPECT_EQ(not_ready(h), (std::vector<std::string>{"hal:1", "perception:4", "gamecontroller:5"}));
  EXPECT_EQ(h.restarts(), 6u);
  EXPECT_EQ(h.restarts_window(), 2u);

  // Restarted by hand (a new launcher run would reset the counters; this one keeps them).
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_READY, 1},
                                 {"perception", nao::PROCESS_READY, 5},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0 + 2 * kS);
  h = make_at(a, t0 + 2 * kS);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"gamecontroller:5"});
}

TEST(LauncherWatch, ALauncherStartingAgainWithCountersAtZeroCountsNoNegativeRestarts)
{
  HealthAggregator a(launcher_config(3, 60));
  const uint64_t t0 = 10 * kS;
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 2}, {"perception", nao::PROCESS_READY, 4}}), t0);
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 2}, {"perception", nao::PROCESS_READY, 5}}), t0 + kS);
  auto h = make_at(a, t0 + kS);
  EXPECT_EQ(h.restarts(), 7u);
  EXPECT_EQ(h.restarts_window(), 1u);

  // The launcher was restarted: its counters begin at 0 again.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_STARTING, 0}, {"perception", nao::PROCESS_STARTING, 0}}),
                       t0 + 3 * kS);
  h = make_at(a, t0 + 3 * kS);
  EXPECT_EQ(h.restarts(), 0u);
  EXPECT_EQ(h.restarts_window(), 1u) << "neither a negative count nor an unsigned wrap-around";
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_EQ(not_ready(h), (std::vector<std::string>{"motion:1", "perception:1"}));

  // What the new launcher counts from 0 are new restarts; a process it adds is counted too.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0},
                                 {"perception", nao::PROCESS_BACKOFF, 2},
                                 {"logger", nao::PROCESS_READY, 1}}),
                       t0 + 4 * kS);
  h = make_at(a, t0 + 4 * kS);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 4u);
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
}

TEST(LauncherWatch, ALauncherStartingAgainIsToldByItsStatusNumberEvenWhenACounterGrewPastTheOld)
{
  HealthAggregator a(launcher_config(10, 60));
  const uint64_t t0 = 10 * kS;
  auto numbered = [](nao::LauncherStatus s, uint32_t seq) {
    s.header().seq(seq);
    return s;
  };
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 1}}), 40), t0);
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 1}}), 41), t0 + kS);
  // A new launcher run (numbering from 1 again) whose perception has already restarted twice:
  // 2 is above the old counter 1, yet both restarts are new.
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 2}}), 3), t0 + 2 * kS);
  auto h = make_at(a, t0 + 2 * kS);
  EXPECT_EQ(h.restarts(), 2u);
  EXPECT_EQ(h.restarts_window(), 2u);
  // The same run goes on: only growth counts.
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 3}}), 4), t0 + 3 * kS);
  h = make_at(a, t0 + 3 * kS);
  EXPECT_EQ(h.restarts_window(), 3u);
}

TEST(LauncherWatch, AStaleLauncherIsLostItsProcessStatesUnknownItsRestartsKept)
{
  HealthAggregator a(launcher_config(1, 60));
  const uint64_t t0 = 10 * kS;
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_BACKOFF, 1}}), t0);
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_BACKOFF, 2}}), t0 + kS);
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_FAILED, 3}}), t0 + 2 * kS);
  auto h = make_at(a, t0 + 4 * kS);  // 2 s after the last status, timeout 3 s: still fresh
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS | nao::WARN_PROCESS_FAILED);
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"perception:4"});

  h = make_at(a, t0 + 5 * kS + 500 * kMs);  // 3.5 s of silence
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS | nao::WARN_LAUNCHER_LOST);
  ASSERT_EQ(h.warning_names().size(), 2u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "restarts");
  EXPECT_EQ(h.warning_names()[1].to_string(), "launcher_lost");
  EXPECT_TRUE(h.not_ready().empty()) << "what the launcher said 3.5 s ago is not known now";
  EXPECT_NEAR(h.launcher_age_s(), 3.5, 1e-3);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 2u);

  // It talks again.
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_READY, 3}}), t0 + 6 * kS);
  h = make_at(a, t0 + 6 * kS);
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
  h = make_at(a, t0 + 72 * kS);  // long after: the restarts aged out, the launcher silent again
  EXPECT_EQ(h.warnings(), nao::WARN_LAUNCHER_LOST);
  EXPECT_EQ(h.restarts_window(), 0u);
}

TEST(LauncherWatch, CountsEveryRestartBeyondItsSampleBound)
{
  LauncherWatch w({0, 3600, 3});
  uint64_t t = kS;
  w.update(launcher({{"perception", nao::PROCESS_READY, 0}}), t);
  for (uint32_t i = 1; i <= 400; ++i) w.update(launcher({{"perception", nao::PROCESS_BACKOFF, i}}), t += kS);
  EXPECT_EQ(w.restarts_in_window(t), 400u);
  EXPECT_EQ(w.restarts(), 400u);
  nao::RobotHealth h;
  EXPECT_EQ(w.fill(h, t), nao::WARN_RESTARTS);
  EXPECT_EQ(h.restarts_window(), 400u);
}

TEST(LauncherWatch, RejectsANonPositiveWindowOrTimeout)
{
  EXPECT_THROW(LauncherWatch({1, 0, 3}), std::invalid_argument);
  EXPECT_THROW(LauncherWatch({1, 60, -1}), std::invalid_argument);
  auto c = config();
  c.launcher.restarts_window_s = NAN;
  EXPECT_THROW(HealthAggregator{c}, std::invalid_argument);
}
