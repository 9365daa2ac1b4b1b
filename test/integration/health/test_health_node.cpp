// The health node as a real process (naostack-node health) over Fast DDS on loopback: what a
// simulated LoLA bridge (this test, publishing nao/sensors, nao/hal_status and nao/logger_status
// through the runtime, so its nao/service_status carries real counters) sends must come back on
// team/health: battery, temperatures, frame rates, CPU/load/memory from configured files, falls,
// warnings, version and config hash; and LEDs when enabled.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "services/health/health.hpp"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using naostack::test::Process;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

using naostack::test::TempDir;

namespace {

constexpr const char* kRobot = "hbot";

// Stands in for hal_nao (and the logger): the values health must report.
class FakeHal : public runtime::Node {
public:
  explicit FakeHal(runtime::NodeContext& ctx)
      : Node(ctx), sensors_(publish(topics::sensors)), hal_(publish(topics::hal_status)),
        logger_(publish(topics::logger_status))
  {
    every(std::chrono::milliseconds(12), [this] { frame(); });
    every(std::chrono::seconds(1), [this] { status(); });
  }
  std::atomic<bool> tilted{false};
  std::atomic<bool> silent{false};

private:
  void frame()
  {
    if (silent) return;
    nao::SensorFrame s;
    s.battery_charge(0.64f);
    s.battery_current_a(-0.9f);
    s.battery_status(0.f);
    s.battery_temperature_c(36.f);
    for (size_t j = 0; j < nao::JOINT_COUNT; ++j) s.temperature_c()[j] = 30.f + 0.5f * static_cast<float>(j);
    s.temperature_c()[10] = 71.5f;  // LKneePitch the hottest
    s.angles_rad()[0] = 0.02f;
    s.angles_rad()[1] = tilted ? 1.45f : 0.05f;
    sensors_.publish(s);
  }
  void status()
  {
    nao::HalStatus h;
    h.connected(true);
    h.lost_frames(2);
    hal_.publish(h);
    nao::LoggerStatus l;
    l.logging(true);
    l.buffer_bytes(1000);
    l.buffer_used_bytes(250);
    logger_.publish(l);
  }
  runtime::Publication<nao::SensorFrame>& sensors_;
  runtime::Publication<nao::HalStatus>& hal_;
  runtime::Publication<nao::LoggerStatus>& logger_;
};

// What comes back: team/health, nao/leds, and the fake hal's own nao/service_status.
class Listener : public runtime::Node {
public:
  explicit Listener(runtime::NodeContext& ctx) : Node(ctx)
  {
    subscribe(topics::health, [this](const nao::RobotHealth& h) {
      std::lock_guard l(mu);
      health = h;
      ++health_count;
    });
    subscribe(topics::leds, [this](const nao::LedCommand& c) {
      std::lock_guard l(mu);
      leds = c;
    });
    subscribe(topics::service_status, [this](const nao::ServiceStatus& s) {
      std::lock_guard l(mu);
      if (s.service().to_string() == "fake_hal") hal_statuses.push_back(s);
    });
  }
  std::mutex mu;
  std::optional<nao::RobotHealth> health;
  int health_count = 0;
  std::optional<nao::LedCommand> leds;
  std::vector<nao::ServiceStatus> hal_statuses;
};

const nao::TopicStats* topic(const nao::RobotHealth& h, const std::string& name)
{
  for (const auto& t : h.topics()) {
    if (t.topic().to_string() == name) return &t;
  }
  return nullptr;
}

bool has_warning(const nao::RobotHealth& h, const std::string& name)
{
  for (const auto& w : h.warning_names()) {
    if (w.to_string() == name) return true;
  }
  return false;
}

template <class Pred> bool wait_until(Listener& l, Pred pred, double timeout_s)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    {
      std::lock_guard lock(l.mu);
      if (l.health && pred(*l.health)) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace

TEST(HealthNode, ReportsWhatTheRobotSendsOnTeamHealth)
{
  TempDir tmp;
  const auto temp = tmp.write("temp", "61500\n");
  const auto load = tmp.write("loadavg", "0.42 0.30 0.20 1/234 5678\n");
  const auto mem = tmp.write("meminfo", "MemTotal:  4000000 kB\nMemFree: 1 kB\nMemAvailable: 3000000 kB\n");
  // The numbers come from the robot's identity (the identity node, composed with health here).
  tmp.write("overlay/identity.yaml", "player_number: 4\nteam_number: 7\n");
  tmp.write("overlay/health.yaml",
            "system:\n  cpu_temperature_path: " + temp + "\n  loadavg_path: " + load + "\n  meminfo_path: " + mem +
                "\n"
                "thresholds:\n  rate_min_hz: [10.0, 25.0, 25.0]\n"  // a loaded CI machine: only a broken rate warns
                "leds:\n  enabled: true\n");

  runtime::ParticipantOptions po;
  po.robot = kRobot;
  runtime::Participant participant(po);
  auto empty = runtime::Params::from_string("", "test");
  runtime::NodeContext hal_ctx{participant, empty, "fake_hal", true};
  runtime::NodeContext listen_ctx{participant, empty, "listener", false};
  FakeHal hal(hal_ctx);
  Listener listener(listen_ctx);

  Process health({naostack::test::bin("naostack-node"), "identity,health", "--robot", kRobot, "--overlay",
                  (tmp.path() / "overlay").string()});
  ASSERT_TRUE(wait_until(
      listener,
      [](const nao::RobotHealth& h) {
        const auto* t = topic(h, "fake_hal:nao/sensors");
        return t && t->rate_hz() > 0 && h.battery_charge() > 0 && h.logger_fill() > 0 && h.lost_frames() == 2 &&
               h.identity_revision() > 0;
      },
      20))
      << [&] {
           std::lock_guard l(listener.mu);
           if (!listener.health)
             return std::string("no team/health sample at all") + (health.running() ? "" : " (naostack-node died)");
           std::string d = std::to_string(listener.health_count) + " samples; battery " +
                           std::to_string(listener.health->battery_charge()) + ", logger " +
                           std::to_string(listener.health->logger_fill()) + ", lost " +
                           std::to_string(listener.health->lost_frames()) + ", topics:";
           for (const auto& t : listener.health->topics())
             d += " " + t.topic().to_string() + "@" + std::to_string(t.rate_hz());
           return d;
         }();

  nao::RobotHealth h;
  std::vector<nao::ServiceStatus> statuses;
  {
    std::lock_guard l(listener.mu);
    h = *listener.health;
    statuses = listener.hal_statuses;
  }
  EXPECT_EQ(h.robot_name().to_string(), kRobot);
  EXPECT_EQ(h.player_number(), 4);
  EXPECT_EQ(h.team_number(), 7);
  EXPECT_FALSE(h.goalkeeper());
  EXPECT_FLOAT_EQ(h.battery_charge(), 0.64f);
  EXPECT_FLOAT_EQ(h.battery_current_a(), -0.9f);
  EXPECT_FLOAT_EQ(h.battery_temperature_c(), 36.f);
  EXPECT_FALSE(h.battery_charging());
  EXPECT_FLOAT_EQ(h.joint_temperature_c()[0], 30.f);
  EXPECT_FLOAT_EQ(h.joint_temperature_c()[24], 42.f);
  EXPECT_EQ(h.hottest_joint(), 10);
  EXPECT_FLOAT_EQ(h.joint_temperature_c()[10], 71.5f);
  EXPECT_FLOAT_EQ(h.cpu_temperature_c(), 61.5f);
  EXPECT_FLOAT_EQ(h.load_1min(), 0.42f);
  EXPECT_NEAR(h.memory_total_mb(), 3906.25f, 0.01);
  EXPECT_NEAR(h.memory_used_mb(), 976.5625f, 0.01);
  EXPECT_FLOAT_EQ(h.logger_fill(), 0.25f);
  EXPECT_EQ(h.lost_frames(), 2u);
  EXPECT_EQ(h.falls(), 0u);
  EXPECT_EQ(h.software_version().to_string(), NAOSTACK_GIT_HASH);
  EXPECT_EQ(h.config_hash().to_string(), health::hash_config_dir(runtime::config_dir().string()));
  EXPECT_EQ(h.warnings(), 0u) << (h.warning_names().empty() ? "" : h.warning_names()[0].to_string());
  EXPECT_GT(h.uptime_s(), 0.f);

  // The frame rate is the one the bridge's runtime counted (same status sample, same numbers),
  // and near the 83 Hz it published at.
  const auto* rate = topic(h, "fake_hal:nao/sensors");
  ASSERT_NE(rate, nullptr);
  EXPECT_TRUE(rate->output());
  bool same_sample = false;
  for (const auto& s : statuses) {
    for (const auto& t : s.topics()) {
      if (t.topic().to_string() == "nao/sensors" && t.count() == rate->count()) {
        same_sample = true;
        EXPECT_FLOAT_EQ(t.rate_hz(), rate->rate_hz());
      }
    }
  }
  EXPECT_TRUE(same_sample) << "no fake_hal status with count " << rate->count();
  EXPECT_GT(rate->rate_hz(), 40.f);
  EXPECT_LT(rate->rate_hz(), 90.f);
  // health's own input counter is there too.
  EXPECT_NE(topic(h, "health:nao/sensors"), nullptr);

  // LEDs: 6 of 10 ear segments for 64 %, green eyes without warnings.
  ASSERT_TRUE(wait_until(
      listener, [&](const nao::RobotHealth&) { return listener.leds.has_value(); }, 5));
  {
    std::lock_guard l(listener.mu);
    int lit = 0;
    for (float v : listener.leds->l_ear()) lit += v > 0.5f;
    EXPECT_EQ(lit, 6);
    EXPECT_FLOAT_EQ(listener.leds->l_eye()[0], 0.f);  // red
    EXPECT_FLOAT_EQ(listener.leds->l_eye()[8], 1.f);  // green
  }

  // The robot falls: counted once, "fallen" while lying.
  hal.tilted = true;
  ASSERT_TRUE(wait_until(
      listener, [](const nao::RobotHealth& h) { return h.falls() == 1 && has_warning(h, "fallen"); }, 5));
  hal.tilted = false;
  ASSERT_TRUE(wait_until(
      listener, [](const nao::RobotHealth& h) { return h.falls() == 1 && h.warnings() == 0; }, 5));

  // hal_nao goes quiet: no_sensors within the 1 s timeout (plus a publish period).
  hal.silent = true;
  ASSERT_TRUE(wait_until(
      listener,
      [](const nao::RobotHealth& h) { return (h.warnings() & nao::WARN_NO_SENSORS) && has_warning(h, "no_sensors"); },
      5));

  EXPECT_EQ(health.stop(), 0) << "naostack-node health did not stop cleanly";
}

TEST(HealthNode, ABadParameterStopsItWithTheFileAndKeyNamed)
{
  TempDir tmp;
  tmp.write("overlay/health.yaml", "thresholds:\n  battery_low: lots\n");
  Process health({naostack::test::bin("naostack-node"), "health", "--robot", kRobot, "--overlay",
                  (tmp.path() / "overlay").string()},
                 {}, {.merge_stderr = true});
  EXPECT_EQ(health.wait(15s), 1);
  const std::string out = health.out();
  EXPECT_NE(out.find("thresholds.battery_low"), std::string::npos) << out;
  EXPECT_NE(out.find("health.yaml"), std::string::npos) << out;
}
