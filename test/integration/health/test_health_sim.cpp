// End to end with the simulator: naostack-lola-sim (LoLA socket) -> naostack-hal (hal_nao) ->
// naostack-node health, three processes over a real Unix socket and Fast DDS on loopback. What
// the simulator sends (as hal_nao publishes it on nao/sensors) must be what team/health reports:
// battery, temperatures, and hal_nao's frame rate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using naostack::test::Process;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx) : Node(ctx)
  {
    subscribe(topics::sensors, [this](const nao::SensorFrame& s) {
      std::lock_guard l(mu);
      sensors = s;
      const uint64_t now = runtime::now_ns();
      currents.push_back({now, s.battery_current_a()});
      while (!currents.empty() && now - currents.front().first > 1'500'000'000ull) currents.pop_front();
    });
    subscribe(topics::health, [this](const nao::RobotHealth& h) {
      std::lock_guard l(mu);
      health = h;
      sensors_at_health = sensors;  // the newest frame health could have seen
      // Health's frame is up to a second older, and the battery current steps when hal's safety
      // state changes the joints' stiffness: the range over the last 1.5 s.
      current_lo = current_hi = sensors ? sensors->battery_current_a() : 0.f;
      for (const auto& [t, a] : currents) {
        current_lo = std::min(current_lo, a);
        current_hi = std::max(current_hi, a);
      }
    });
  }
  std::mutex mu;
  std::optional<nao::SensorFrame> sensors, sensors_at_health;
  std::deque<std::pair<uint64_t, float>> currents;  // (receipt time, battery current)
  float current_lo = 0, current_hi = 0;
  std::optional<nao::RobotHealth> health;
};

const nao::TopicStats* topic(const nao::RobotHealth& h, const std::string& name)
{
  for (const auto& t : h.topics()) {
    if (t.topic().to_string() == name) return &t;
  }
  return nullptr;
}

}  // namespace

TEST(HealthWithSimulator, ReportsTheSimulatedBatteryTemperaturesAndFrameRate)
{
  const naostack::test::TempDir dir("naostack-health-sim");
  const std::string socket = (dir / "robocup").string();
  dir.write("hal_nao.yaml", "socket_path: " + socket + "\nlock_memory: false\n");
  const std::string robot = "simbot" + std::to_string(getpid());

  runtime::ParticipantOptions po;
  po.robot = robot;
  runtime::Participant participant(po);
  auto empty = runtime::Params::from_string("", "test");
  runtime::NodeContext ctx{participant, empty, "probe", false};
  Probe probe(ctx);

  // The simulator gets a real-time priority like LoLA (hal_nao's own tests do the same): on a
  // machine loaded with builds, normal threads see gaps of hundreds of milliseconds.
  Process sim({naostack::test::bin("naostack-lola-sim"), "--socket", socket, "--realtime-priority", "60"});
  Process hal({naostack::test::bin("naostack-hal"), "--overlay", dir.path().string(), "--robot", robot, "hal_nao"});
  Process health({naostack::test::bin("naostack-node"), "health", "--robot", robot});

  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool ok = false;
  while (!ok && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::lock_guard l(probe.mu);
    // hal_nao's first status comes 250 ms after it started, before or just after it connected:
    // that window's rate is honestly low. Wait for a window in which it streamed throughout.
    ok = probe.health && probe.sensors_at_health && topic(*probe.health, "hal_nao:nao/sensors") &&
         topic(*probe.health, "hal_nao:nao/sensors")->rate_hz() > 60.f && std::isfinite(probe.health->battery_charge());
  }
  ASSERT_TRUE(ok) << "no team/health with hal_nao's counters at over 60 Hz (sim " << sim.running() << ", hal "
                  << hal.running() << ", health " << health.running() << ")";
  std::lock_guard l(probe.mu);
  const auto& h = *probe.health;
  const auto& s = *probe.sensors_at_health;
  // The battery drains and warms slowly: health's frame is at most a second older than ours.
  EXPECT_NEAR(h.battery_charge(), s.battery_charge(), 0.01);
  EXPECT_GT(h.battery_charge(), 0.f);
  EXPECT_GE(h.battery_current_a(), probe.current_lo - 0.5f) << "frames of the last 1.5 s: " << probe.current_lo;
  EXPECT_LE(h.battery_current_a(), probe.current_hi + 0.5f) << "frames of the last 1.5 s: up to " << probe.current_hi;
  EXPECT_NEAR(h.battery_temperature_c(), s.battery_temperature_c(), 0.5);
  for (size_t j = 0; j < nao::JOINT_COUNT; ++j) {
    EXPECT_NEAR(h.joint_temperature_c()[j], s.temperature_c()[j], 0.5) << "joint " << j;
  }
  const float rate = topic(h, "hal_nao:nao/sensors")->rate_hz();
  EXPECT_GT(rate, 60.f) << "LoLA runs at 83 Hz";
  EXPECT_LT(rate, 90.f);
  EXPECT_EQ(h.robot_name().to_string(), robot);
  EXPECT_FALSE(h.warnings() & nao::WARN_NO_SENSORS);

  EXPECT_EQ(health.stop(), 0);
  hal.stop();
  sim.stop();
}
