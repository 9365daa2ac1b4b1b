// hal_nao end to end: naostack-lola-sim and naostack-hal as separate processes, a real Unix
// socket between them, real Fast DDS (loopback profile, this test's domain) to this test.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "hal_nao/lola_layout.hpp"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

using test::bin;
using test::Process;
using test::TempDir;

// The test's side of DDS: publishes joint commands, records sensors and hal status.
class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx) : Node(ctx)
  {
    command_pub_ = &publish(topics::joint_command);
    subscribe(topics::sensors, [this](const nao::SensorFrame& s) {
      std::lock_guard lock(mu);
      last_sensors = s;
      stamps.push_back(s.header().stamp_ns());
      seqs.push_back(s.header().seq());
      ++sensor_count;
    });
    subscribe(topics::hal_status, [this](const nao::HalStatus& s) {
      std::lock_guard lock(mu);
      last_status = s;
      ++status_count;
    });
  }
  void command(float head_yaw, float stiffness)
  {
    nao::JointCommand c;
    auto pose = c.position_rad();
    pose.fill(0.0f);
    pose[lola::LShoulderPitch] = pose[lola::RShoulderPitch] = 1.57f;
    pose[lola::HeadYaw] = head_yaw;
    c.position_rad(pose);
    auto st = c.stiffness();
    st.fill(stiffness);
    c.stiffness(st);
    c.sonar_enable({true, true});
    command_pub_->publish(c);
  }
  size_t command_matched() const { return command_pub_->matched(); }

  std::mutex mu;
  nao::SensorFrame last_sensors;
  nao::HalStatus last_status;
  std::vector<uint64_t> stamps;
  std::vector<uint32_t> seqs;
  uint64_t sensor_count = 0;
  uint64_t status_count = 0;

private:
  runtime::Publication<nao::JointCommand>* command_pub_ = nullptr;
};

// Publishes commands at 83 Hz while alive (the motion side).
class Motion {
public:
  Motion(Probe& p, float head_yaw, float stiffness)
      : thread_([this, &p, head_yaw, stiffness] {
          while (!stop_) {
            p.command(head_yaw, stiffness);
            std::this_thread::sleep_for(12ms);
          }
        })
  {}
  ~Motion() { stop(); }
  void stop()
  {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

template <class F> bool wait_for(F f, std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}

// Reads one number array or scalar out of the simulator's state file.
std::vector<double> state_array(const std::filesystem::path& file, const std::string& key)
{
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  const std::regex re("\"" + key + "\":\\[?([-0-9.e,]*)");
  std::smatch m;
  std::vector<double> out;
  if (!std::regex_search(s, m, re)) return out;
  std::stringstream list(m[1].str());
  std::string item;
  while (std::getline(list, item, ',')) {
    if (!item.empty()) out.push_back(std::stod(item));
  }
  return out;
}

class HalIntegration : public ::testing::Test {
protected:
  void SetUp() override
  {
    socket_ = (dir_.path() / "robocup").string();
    state_ = dir_.path() / "state.json";
    // Overlay: this test's socket. The cycle keeps its SCHED_FIFO priority (and the simulator
    // gets one, like LoLA): on a machine loaded with builds, normal-priority threads see gaps of
    // hundreds of milliseconds, which the reconnect logic would rightly act on. No mlockall.
    std::ofstream(dir_.path() / "hal_nao.yaml") << "socket_path: " << socket_ << "\nlock_memory: false\n";
    participant_ = std::make_unique<runtime::Participant>(runtime::ParticipantOptions{});
    ctx_ = std::make_unique<runtime::NodeContext>(runtime::NodeContext{*participant_, params_, "hal_it_probe", false});
    probe_ = std::make_unique<Probe>(*ctx_);
  }
  void TearDown() override
  {
    probe_->shutdown();
    probe_.reset();
  }
  std::unique_ptr<Process> start_sim(std::vector<std::string> extra = {})
  {
    std::vector<std::string> argv = {bin("naostack-lola-sim"), "--socket", socket_, "--state-file", state_.string(),
                                     "--realtime-priority",    "60"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<Process>(argv);
  }
  std::unique_ptr<Process> start_hal()
  {
    return std::make_unique<Process>(std::vector<std::string>{bin("naostack-hal"), "--overlay", dir_.path().string(),
                                                              "--robot", robot(), "hal_nao"});
  }
  std::string robot() const { return participant_->robot(); }
  float sensed(int joint, bool stiffness)
  {
    std::lock_guard lock(probe_->mu);
    return stiffness ? probe_->last_sensors.stiffness()[joint] : probe_->last_sensors.position_rad()[joint];
  }
  nao::HalStatus status()
  {
    std::lock_guard lock(probe_->mu);
    return probe_->last_status;
  }
  uint64_t sensor_count()
  {
    std::lock_guard lock(probe_->mu);
    return probe_->sensor_count;
  }

  TempDir dir_;
  std::string socket_;
  std::filesystem::path state_;
  runtime::Params params_;
  std::unique_ptr<runtime::Participant> participant_;
  std::unique_ptr<runtime::NodeContext> ctx_;
  std::unique_ptr<Probe> probe_;
};

}  // namespace

TEST_F(HalIntegration, CommandReachesTheSimulatedJointsAndSensorsArriveAt83Hz)
{
  auto sim = start_sim();
  auto hal = start_hal();
  ASSERT_TRUE(wait_for([&] { return sensor_count() > 20; }, 15s)) << "no nao/sensors from hal_nao";
  // Rate over 2 s, from what hal_nao published (seq, stamps): 83.3 Hz.
  {
    std::lock_guard lock(probe_->mu);
    probe_->stamps.clear();
    probe_->seqs.clear();
  }
  std::this_thread::sleep_for(2s);
  {
    std::lock_guard lock(probe_->mu);
    ASSERT_GT(probe_->stamps.size(), 100u);
    const double span_s = static_cast<double>(probe_->stamps.back() - probe_->stamps.front()) * 1e-9;
    const double published = static_cast<double>(probe_->seqs.back() - probe_->seqs.front());
    // The frame period: median over consecutive samples (robust to a rare scheduling hiccup of
    // this shared machine), and the overall rate with room for one such hiccup.
    std::vector<double> periods;
    for (size_t i = 1; i < probe_->stamps.size(); ++i) {
      const uint32_t ds = probe_->seqs[i] - probe_->seqs[i - 1];
      if (ds > 0) periods.push_back(static_cast<double>(probe_->stamps[i] - probe_->stamps[i - 1]) / ds);
    }
    std::sort(periods.begin(), periods.end());
    const double median_hz = 1e9 / periods[periods.size() / 2];
    EXPECT_NEAR(median_hz, 1e9 / lola::kCyclePeriodNs, 2.0) << "frame period";
    EXPECT_NEAR(published / span_s, 1e9 / lola::kCyclePeriodNs, 8.0) << "published rate over 2 s";
    EXPECT_GE(static_cast<double>(probe_->stamps.size() - 1), 0.8 * published) << "received most of them";
  }
  ASSERT_TRUE(wait_for([&] { return probe_->command_matched() > 0; }, 5s));
  Motion motion(*probe_, 0.5f, 0.8f);
  EXPECT_TRUE(wait_for([&] { return std::fabs(sensed(lola::HeadYaw, false) - 0.5f) < 0.02f; }, 5s))
      << "HeadYaw measured " << sensed(lola::HeadYaw, false);
  EXPECT_FLOAT_EQ(sensed(lola::HeadYaw, true), 0.8f);
  ASSERT_TRUE(wait_for(
      [&] {
        const auto c = state_array(state_, "commanded_position_rad");
        return c.size() == 25 && std::fabs(c[lola::HeadYaw] - 0.5) < 1e-6;
      },
      3s))
      << "the simulator's joint got the command";
  EXPECT_TRUE(wait_for([&] { return status().safety_state() == 0 && status().frames() > 100; }, 3s));
  EXPECT_TRUE(status().connected());
  EXPECT_EQ(status().decode_errors(), 0u);
  EXPECT_EQ(status().lost_frames() > 0 || status().body_disconnects() == 0, true);
  EXPECT_GT(status().reply_latency_p99_us(), 0.0f) << "last second's reply latency reported";
  EXPECT_GE(status().reply_latency_p99_us(), status().reply_latency_p50_us());
  EXPECT_TRUE(hal->running());
}

TEST_F(HalIntegration, SafetySequenceWhenCommandsStop)
{
  auto sim = start_sim();
  auto hal = start_hal();
  ASSERT_TRUE(wait_for([&] { return sensor_count() > 20 && probe_->command_matched() > 0; }, 15s));
  auto motion = std::make_unique<Motion>(*probe_, 0.2f, 0.9f);
  ASSERT_TRUE(wait_for([&] { return std::fabs(sensed(lola::LKneePitch, true) - 0.9f) < 1e-6; }, 5s));
  motion.reset();  // motion goes away
  const auto stopped = std::chrono::steady_clock::now();
  // Holding within a few frames: low stiffness (0.3).
  EXPECT_TRUE(wait_for([&] { return std::fabs(sensed(lola::LKneePitch, true) - 0.3f) < 1e-6; }, 500ms))
      << sensed(lola::LKneePitch, true);
  EXPECT_LT(std::chrono::steady_clock::now() - stopped, 500ms);
  // After sit_after_s (1 s): sitting down at 0.6, the knee bending towards 2.11 rad.
  EXPECT_TRUE(wait_for([&] { return std::fabs(sensed(lola::LKneePitch, true) - 0.6f) < 1e-6; }, 2s));
  EXPECT_GT(std::chrono::steady_clock::now() - stopped, 900ms);
  std::this_thread::sleep_for(1s);
  const float knee_mid = sensed(lola::LKneePitch, false);
  EXPECT_GT(knee_mid, 0.3f) << "moving towards the sitting pose";
  // About 2 s later: limp, eyes red, reported as safety state 3.
  EXPECT_TRUE(wait_for([&] { return sensed(lola::LKneePitch, true) == 0.0f; }, 3s));
  EXPECT_NEAR(sensed(lola::LKneePitch, false), 2.11f, 0.15f) << "sat down";
  EXPECT_TRUE(wait_for(
      [&] {
        const auto eye = state_array(state_, "l_eye");
        return eye.size() == 24 && eye[0] == 1.0 && eye[8] == 0.0 && eye[16] == 0.0;
      },
      2s))
      << "eyes red";
  EXPECT_TRUE(wait_for([&] { return status().safety_state() == 3; }, 3s));
  // Motion comes back: commanded again.
  Motion again(*probe_, 0.0f, 0.7f);
  EXPECT_TRUE(wait_for([&] { return std::fabs(sensed(lola::LKneePitch, true) - 0.7f) < 1e-6; }, 3s));
}

TEST_F(HalIntegration, SimulatorKilledAndRestartedReconnectsIntoTheSafeState)
{
  auto sim = start_sim();
  auto hal = start_hal();
  ASSERT_TRUE(wait_for([&] { return sensor_count() > 20 && probe_->command_matched() > 0; }, 15s));
  {
    Motion motion(*probe_, 0.6f, 1.0f);
    ASSERT_TRUE(wait_for(
        [&] {
          const auto s = state_array(state_, "stiffness");
          return s.size() == 25 && s[0] == 1.0;
        },
        5s));
    sim->signal(SIGKILL);
    sim->wait(5s);  // LoLA dies while the command is live
  }
  std::filesystem::remove(state_);
  ASSERT_TRUE(wait_for([&] { return !status().connected(); }, 4s)) << "hal_nao reports the loss";
  sim = start_sim();
  ASSERT_TRUE(wait_for([&] { return status().connected() && status().reconnects() >= 1; }, 8s))
      << "reconnects " << status().reconnects() << " " << status().last_error();
  // The new LoLA gets the safe state (holding at 0.3), never the stale command (1.0, 0.6 rad).
  ASSERT_TRUE(
      wait_for([&] { return state_array(state_, "replies").size() == 1 && state_array(state_, "replies")[0] > 5; },
               5s));
  const auto stiff = state_array(state_, "stiffness");
  const auto cmd = state_array(state_, "commanded_position_rad");
  ASSERT_EQ(stiff.size(), 25u);
  EXPECT_LT(stiff[0], 0.99) << "stale stiffness replayed";
  EXPECT_NE(cmd[lola::HeadYaw], 0.6) << "stale position replayed";
  EXPECT_TRUE(hal->running());
}

TEST_F(HalIntegration, MalformedAndTruncatedFramesAreCountedAndNothingCrashes)
{
  auto sim = start_sim({"--fault", "malformed@0.5:6", "--fault", "truncated@1.0:3"});
  auto hal = start_hal();
  ASSERT_TRUE(wait_for([&] { return sensor_count() > 20; }, 15s));
  ASSERT_TRUE(wait_for([&] { return status().decode_errors() >= 9; }, 6s)) << status().decode_errors();
  EXPECT_EQ(status().decode_errors(), 9u) << status().last_error();
  EXPECT_EQ(status().reconnects(), 0u);
  const uint64_t before = sensor_count();
  EXPECT_TRUE(wait_for([&] { return sensor_count() > before + 50; }, 3s)) << "still publishing";
  EXPECT_TRUE(hal->running());
  EXPECT_TRUE(sim->running());
  // Bad frames were answered too: every frame sent has its reply (the newest may be in flight).
  // Whether each came before the next frame is timing (bench_hal's missed replies): a host stall
  // of over 12 ms here made one late once, an answer all the same.
  const auto snapshot = dir_.path() / "state-snapshot.json";  // one state, read three times
  std::filesystem::copy_file(state_, snapshot);
  const double frames = state_array(snapshot, "frames_sent").at(0) + state_array(snapshot, "faulty_frames_sent").at(0);
  const double replies = state_array(snapshot, "replies").at(0);
  EXPECT_GE(replies, frames - 1) << "frames " << frames;
  EXPECT_LE(replies, frames);
}
