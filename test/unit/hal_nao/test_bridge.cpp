// LolaBridge against the LoLA simulator over a real Unix socket (same process, no DDS).
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

#include "hal_nao/lola_bridge.hpp"
#include "services/runtime/params.hpp"
#include "sim/lola/lola_frames.hpp"
#include "sim/lola/lola_simulator.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

using naostack::test::TempDir;

namespace {

struct CountingSink : lola::FrameSink {
  std::atomic<uint64_t> frames{0};
  std::atomic<float> head_yaw{0};
  std::atomic<float> stiffness{-1};
  std::atomic<float> sonar_left{0};
  void on_frame(const lola::SensorFrame& f, uint64_t, uint64_t) override
  {
    head_yaw = f.position_rad[lola::HeadYaw];
    stiffness = f.stiffness[lola::HeadYaw];
    sonar_left = f.sonar_m[lola::Left];
    ++frames;
  }
};

// What the robot runs (config/hal_nao.yaml: real-time cycle at priority 50, which matters here:
// with builds saturating this machine, normal-priority threads see gaps of hundreds of
// milliseconds), with the changes the test needs.
lola::BridgeConfig bridge_config(const std::string& socket)
{
  auto c = lola::bridge_table().read(runtime::Params::load(runtime::config_dir() / "hal_nao.yaml"));
  c.socket_path = socket;        // the simulator's, in the test's folder
  c.lock_memory = false;         // a test process may not mlockall
  c.silence_reconnect_ms = 400;  // reconnect cases finish in well under the robot's 1 s
  c.backoff_initial_ms = 20;
  c.backoff_max_ms = 200;
  return c;
}

// The simulator's options: its socket in the test's folder, real-time like LoLA.
lola_sim::LolaSimOptions sim_options(const TempDir& dir)
{
  lola_sim::LolaSimOptions so;
  so.socket_path = (dir.path() / "robocup").string();
  so.realtime_priority = 60;
  return so;
}

// A running LoLA simulator with a running bridge connected to it.
struct SimAndBridge {
  explicit SimAndBridge(lola_sim::LolaSimOptions o)
      : so(std::move(o)), sim(so), bridge(bridge_config(so.socket_path), &sink)
  {
    sim.start();
    bridge.start();
  }
  lola_sim::LolaSimOptions so;
  lola_sim::LolaSimulator sim;
  CountingSink sink;
  lola::LolaBridge bridge;
};

template <class F> bool wait_for(F f, std::chrono::milliseconds timeout = 3000ms)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return f();
}

lola::JointTargets targets(float head_yaw, float stiffness)
{
  lola::JointTargets t;
  t.position_rad = lola_sim::standing_pose();
  t.position_rad[lola::HeadYaw] = head_yaw;
  t.stiffness.fill(stiffness);
  return t;
}

}  // namespace

TEST(LolaBridge, CommandReachesTheSimulatedJointsAndEveryFrameIsAnswered)
{
  TempDir dir;
  auto so = sim_options(dir);
  so.obstacles = {lola_sim::Obstacle{0.6, 0.2, 0.1}};
  SimAndBridge r(so);
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > 5; }));
  EXPECT_EQ(r.bridge.stats().safety_state, lola::SafetyState::Holding) << "no command yet: safe state";
  // Commands arrive at the motion rate; the sim's joint follows.
  std::atomic<bool> stop{false};
  std::thread motion([&] {
    while (!stop) {
      r.bridge.set_joint_targets(targets(0.5f, 0.9f));
      std::this_thread::sleep_for(10ms);
    }
  });
  EXPECT_TRUE(wait_for([&] { return std::fabs(r.sim.joints().position_rad[lola::HeadYaw] - 0.5f) < 0.01f; }));
  EXPECT_FLOAT_EQ(r.sim.joints().commanded_position_rad[lola::HeadYaw], 0.5f);
  EXPECT_FLOAT_EQ(r.sim.joints().stiffness[lola::LKneePitch], 0.9f);
  EXPECT_TRUE(wait_for([&] { return std::fabs(r.sink.head_yaw - 0.5f) < 0.01f; })) << "measured position comes back";
  EXPECT_EQ(r.bridge.stats().safety_state, lola::SafetyState::Commanded);
  EXPECT_NEAR(r.sink.sonar_left.load(), 0.6 - 0.0507 - 0.1, 0.05) << "sonar from the obstacle option";
  stop = true;
  motion.join();
  const auto s = r.bridge.stats();
  const auto ss = r.sim.stats();
  // Every frame answered: one reply per frame (the last may be in flight). Whether each came
  // before the next frame is a timing figure of bench_hal (0 on an idle machine), not asserted here.
  EXPECT_GE(ss.replies + 1, ss.frames_sent);
  EXPECT_LE(ss.replies, ss.frames_sent);
  EXPECT_EQ(s.missed_replies, 0u) << "no reply failed to send";
  EXPECT_EQ(ss.reply_errors, 0u) << ss.last_reply_error;
  EXPECT_EQ(s.decode_errors, 0u) << s.last_error;
  EXPECT_GT(s.commands, 0u);
  r.bridge.stop();
}

TEST(LolaBridge, MalformedAndTruncatedFramesAreCountedAndAnswered)
{
  TempDir dir;
  SimAndBridge r(sim_options(dir));
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > 3; }));
  r.sim.send_malformed(4);  // two garbage frames, two with a 24-element Position
  ASSERT_TRUE(wait_for([&] { return r.bridge.stats().decode_errors >= 4; }));
  r.sim.send_truncated(2);
  ASSERT_TRUE(wait_for([&] { return r.bridge.stats().truncated_frames >= 2; }));
  const uint64_t before = r.sink.frames;
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > before + 5; })) << "good frames keep coming after bad ones";
  const auto s = r.bridge.stats();
  EXPECT_EQ(s.decode_errors, 6u) << s.last_error;
  EXPECT_EQ(s.decode_errors_by_kind[static_cast<size_t>(lola::DecodeError::Malformed)], 2u);
  EXPECT_EQ(s.decode_errors_by_kind[static_cast<size_t>(lola::DecodeError::WrongSize)], 2u);
  EXPECT_EQ(s.truncated_frames, 2u);
  EXPECT_EQ(s.reconnects, 0u) << "bad frames do not cost the connection";
  EXPECT_GE(r.sim.stats().replies + 1, r.sim.stats().frames_sent + r.sim.stats().faulty_frames_sent)
      << "bad frames are answered too";
  EXPECT_EQ(r.sim.stats().reply_errors, 0u);
}

TEST(LolaBridge, StallCountsLostFramesAndBodyDisconnect)
{
  TempDir dir;
  SimAndBridge r(sim_options(dir));
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > 3; }));
  r.sim.stall(200ms);  // over 100 ms: body disconnect; under silence_reconnect (400 ms)
  ASSERT_TRUE(wait_for([&] { return r.bridge.stats().body_disconnects == 1; }));
  const uint64_t before = r.sink.frames;
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > before + 3; }));
  const auto s = r.bridge.stats();
  EXPECT_EQ(s.body_disconnects, 1u);
  EXPECT_GE(s.lost_frames, 14u);  // about 200 / 12 - 1
  EXPECT_LE(s.lost_frames, 20u);
  EXPECT_EQ(s.reconnects, 0u);
}

// A LoLA of the test's own on a Unix socket: sends sensor frames on its own schedule (slot k at
// k x 12 ms; a late slot at its time plus a delay; a skipped slot never).
class HandLola {
public:
  explicit HandLola(const std::string& path)
  {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ::unlink(path.c_str());
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 1) != 0)
      throw std::runtime_error("HandLola: cannot listen on " + path);
    lola_sim::SensorValues sv;
    sv.position_rad = lola_sim::standing_pose();
    sv.battery_charge = 1.0f;
    sv.accelerometer_mps2 = {0.0f, 0.0f, -9.81f};
    lola_sim::encode_sensor_frame(frame_, sv, lola::battery_index(lola::BatteryOrder::ChargeStatusCurrentTemp), false);
  }
  ~HandLola()
  {
    if (client_ >= 0) ::close(client_);
    ::close(fd_);
  }
  bool accept()
  {
    client_ = ::accept(fd_, nullptr, nullptr);
    return client_ >= 0;
  }
  // Slots 0..n-1 every 12 ms from now: those in `late` that much later (the next one on time, so
  // it is queued right behind, or sent at once if its time is past), `skipped` ones not at all.
  // A sender that falls behind sends at once and never skips: only `skipped` slots are lost.
  void send(int n, const std::map<int, std::chrono::milliseconds>& late, const std::set<int>& skipped)
  {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < n; ++k) {
      if (skipped.count(k)) continue;
      const auto it = late.find(k);
      std::this_thread::sleep_until(t0 + k * 12ms + (it == late.end() ? 0ms : it->second));
      ::send(client_, frame_.data(), frame_.size(), MSG_NOSIGNAL);
      char drain[4096];
      while (::recv(client_, drain, sizeof drain, MSG_DONTWAIT) > 0) {
      }
    }
  }

private:
  int fd_ = -1, client_ = -1;
  msgpack::sbuffer frame_;
};

TEST(LolaBridge, LateFramesAreNotLostFramesButSkippedOnesAre)
{
  TempDir dir;
  const std::string path = (dir.path() / "robocup").string();
  HandLola lola(path);
  CountingSink sink;
  lola::LolaBridge bridge(bridge_config(path), &sink);
  bridge.start();
  ASSERT_TRUE(lola.accept());
  // One schedule: slots 10 and 30 come 8 ms late (a gap of 20 ms, then 4 ms: the sender, or this
  // machine, was slow), slots 60 and 61 together 14 ms late (the second queued behind the first),
  // slot 100 never comes. Counting every gap over 1.5 cycles as a lost frame made that 4.
  lola.send(130, {{10, 8ms}, {30, 8ms}, {60, 14ms}, {61, 2ms}}, {100});
  ASSERT_TRUE(wait_for([&] { return sink.frames >= 129; }));
  EXPECT_EQ(bridge.stats().lost_frames, 1u) << "only the slot LoLA skipped is lost; late frames came";
  EXPECT_EQ(bridge.stats().body_disconnects, 0u);
  bridge.stop();
}

TEST(LolaBridge, ReconnectsAfterTheSimulatorRestartsAndStartsInTheSafeState)
{
  TempDir dir;
  const auto so = sim_options(dir);
  CountingSink sink;
  lola::LolaBridge bridge(bridge_config(so.socket_path), &sink);
  bridge.start();  // before LoLA exists: retries with backoff
  ASSERT_TRUE(wait_for([&] { return bridge.stats().connect_failures >= 2; }));
  EXPECT_FALSE(bridge.stats().connected);
  EXPECT_NE(bridge.stats().last_error.find("cannot connect"), std::string::npos) << bridge.stats().last_error;

  auto sim = std::make_unique<lola_sim::LolaSimulator>(so);
  sim->start();
  ASSERT_TRUE(wait_for([&] { return sink.frames > 3; }));
  bridge.set_joint_targets(targets(0.7f, 1.0f));
  ASSERT_TRUE(wait_for([&] { return sim->joints().stiffness[0] == 1.0f; }));
  // LoLA goes away while a command is live; a new LoLA comes up.
  sim.reset();
  ASSERT_TRUE(wait_for([&] { return !bridge.stats().connected; }));
  sim = std::make_unique<lola_sim::LolaSimulator>(so);
  sim->start();
  ASSERT_TRUE(wait_for([&] { return bridge.stats().connected && sim->stats().replies > 3; }));
  const auto s = bridge.stats();
  EXPECT_GE(s.reconnects, 1u);
  EXPECT_EQ(s.safety_state, lola::SafetyState::Holding);
  EXPECT_FLOAT_EQ(sim->joints().stiffness[0], 0.3f) << "holding stiffness, not the stale command's 1.0";
  EXPECT_NE(sim->joints().commanded_position_rad[lola::HeadYaw], 0.7f) << "stale command never replayed";
}

TEST(LolaBridge, DroppedClientReconnects)
{
  TempDir dir;
  SimAndBridge r(sim_options(dir));
  ASSERT_TRUE(wait_for([&] { return r.sink.frames > 3; }));
  r.sim.drop_client();
  ASSERT_TRUE(wait_for([&] { return r.bridge.stats().reconnects >= 1 && r.sim.stats().clients_accepted >= 2; }));
  const uint64_t before = r.sink.frames;
  EXPECT_TRUE(wait_for([&] { return r.sink.frames > before + 3; }));
}

TEST(LolaBridge, RejectsCommandsWithNaN)
{
  lola::LolaBridge bridge(bridge_config("/nonexistent/robocup"), nullptr);
  auto t = targets(0.0f, 0.5f);
  t.position_rad[2] = std::numeric_limits<float>::infinity();
  bridge.set_joint_targets(t);
  EXPECT_EQ(bridge.stats().rejected_commands, 1u);
}

TEST(LolaBridge, SocketPathTooLongIsAClearError)
{
  EXPECT_THROW(lola::LolaBridge(bridge_config(std::string(200, 'x')), nullptr), std::invalid_argument);
}
