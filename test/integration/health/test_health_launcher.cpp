// The health node (naostack-node health, a real process) over real Fast DDS on the loopback
// profile, its own domain (test::domain()): this test stands in for the launcher and publishes
// nao/launcher_status in the robot's partition; what it says must arrive on team/health as
// restarts, processes not ready and the warnings restarts / process_failed / launcher_lost — and
// nothing of it while there is no launcher at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "services/runtime/participant.hpp"
#include "test/support/dds.hpp"
#include "test/support/process.hpp"

#include "nao.h"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::TempDir;

namespace {

const char* kRobot = "hlaunch";

runtime::ParticipantOptions participant()
{
  return test::participant_options(kRobot, "health_launcher_test");
}

constexpr uint32_t kLauncherBits = nao::WARN_RESTARTS | nao::WARN_PROCESS_FAILED | nao::WARN_LAUNCHER_LOST;

struct Proc {
  std::string name;
  uint8_t state;
  uint32_t restarts;
};

nao::LauncherStatus status(const std::vector<Proc>& procs)
{
  nao::LauncherStatus s;
  s.robot(kRobot);
  s.stack("robot");
  for (const auto& p : procs) {
    nao::ProcessStatus ps;
    ps.name(p.name);
    ps.nodes(p.name);
    ps.state(p.state);
    ps.restarts(p.restarts);
    ps.last_exit(p.restarts ? -11 : 0);  // SIGSEGV
    s.processes().push_back(ps);
  }
  return s;
}

// Writes nao/launcher_status every 250 ms (the launcher does 1 Hz) until told to stop; `set`
// changes what it says.
class FakeLauncher {
public:
  explicit FakeLauncher(runtime::Participant& p)
  {
    writer_ = p.create_writer("nao/launcher_status", "nao::LauncherStatus", "logging");
    thread_ = std::thread([this] { run(); });
  }
  ~FakeLauncher()
  {
    stop_ = true;
    thread_.join();
  }
  void set(const nao::LauncherStatus& s)
  {
    std::lock_guard l(mu_);
    msg_ = s;
    silent_ = false;
  }
  void silence()
  {
    std::lock_guard l(mu_);
    silent_ = true;
  }

private:
  void run()
  {
    while (!stop_) {
      {
        std::lock_guard l(mu_);
        if (msg_ && !silent_) writer_->write(&*msg_);
      }
      std::this_thread::sleep_for(250ms);
    }
  }
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::mutex mu_;
  std::optional<nao::LauncherStatus> msg_;
  bool silent_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct HealthReader {
  explicit HealthReader(runtime::Participant& p) : p_(p)
  {
    reader_ = p.create_reader("team/health", "nao::RobotHealth", "health");
  }
  ~HealthReader() { p_.destroy(reader_); }
  // The first team/health sample (taken from now on) for which pred holds.
  template <class Pred> std::optional<nao::RobotHealth> wait(Pred pred, std::chrono::milliseconds timeout)
  {
    std::optional<nao::RobotHealth> match;
    test::wait_until(
        [&] {
          nao::RobotHealth h;
          eprosima::fastdds::dds::SampleInfo info;
          while (reader_->take_next_sample(&h, &info) == ReturnCode_t::RETCODE_OK) {
            if (!info.valid_data) continue;
            last = h;
            ++count;
            if (pred(h)) {
              match = h;
              return true;
            }
          }
          return false;
        },
        timeout);
    return match;
  }
  runtime::Participant& p_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::optional<nao::RobotHealth> last;
  int count = 0;
};

std::vector<std::string> names(const nao::RobotHealth& h)
{
  std::vector<std::string> out;
  for (const auto& w : h.warning_names()) out.push_back(w.to_string());
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s)
{
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string describe(const std::optional<nao::RobotHealth>& h)
{
  if (!h) return "no team/health sample at all";
  std::string d = "last: warnings " + std::to_string(h->warnings()) + ", restarts " + std::to_string(h->restarts()) +
                  ", in window " + std::to_string(h->restarts_window()) + ", launcher age " +
                  std::to_string(h->launcher_age_s()) + ", not ready:";
  for (const auto& n : h->not_ready()) d += " " + n.to_string();
  return d;
}

}  // namespace

TEST(HealthLauncher, RestartsAndAFailedProcessArriveOnTeamHealthAndALostLauncherIsSaid)
{
  TempDir overlay("naostack-health-launcher");
  // At most 1 restart a minute; the rest of the defaults as on the robot.
  overlay.write("health.yaml", "launcher:\n  restarts_max: 1\n  restarts_window_s: 60.0\n  timeout_s: 3.0\n");
  runtime::Participant part(participant());
  HealthReader reader(part);
  Process health({test::bin("naostack-node"), "health", "--overlay", overlay.path().string()},
                 test::dds_env(0, kRobot));

  // No launcher (services started by hand): health runs, and nothing of the launcher warns.
  auto h = reader.wait([](const nao::RobotHealth& h) { return h.uptime_s() > 1.5f; }, 20s);
  ASSERT_TRUE(h) << describe(reader.last) << (health.running() ? "" : "; naostack-node died: " + health.err());
  EXPECT_EQ(h->robot_name().to_string(), kRobot);
  EXPECT_EQ(h->warnings() & kLauncherBits, 0u) << describe(h);
  EXPECT_TRUE(std::isnan(h->launcher_age_s()));
  EXPECT_EQ(h->restarts(), 0u);
  EXPECT_EQ(h->restarts_window(), 0u);
  EXPECT_TRUE(h->not_ready().empty());

  // The launcher appears: everything up, perception restarted twice before health saw it.
  FakeLauncher launcher(part);
  launcher.set(status({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_READY, 2}}));
  h = reader.wait([](const nao::RobotHealth& h) { return std::isfinite(h.launcher_age_s()); }, 10s);
  ASSERT_TRUE(h) << "health never saw nao/launcher_status; " << describe(reader.last);
  EXPECT_EQ(h->restarts(), 2u);
  EXPECT_EQ(h->restarts_window(), 0u) << "the first status is the baseline";
  EXPECT_EQ(h->warnings() & kLauncherBits, 0u) << describe(h);
  EXPECT_LT(h->launcher_age_s(), 2.f);
  EXPECT_FLOAT_EQ(h->restarts_window_s(), 60.f);

  // perception crash-loops: back off, again, then the restart limit (FAILED).
  launcher.set(status({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_BACKOFF, 3}}));
  h = reader.wait([](const nao::RobotHealth& h) { return h.restarts_window() == 1; }, 10s);
  ASSERT_TRUE(h) << describe(reader.last);
  EXPECT_EQ(h->warnings() & kLauncherBits, 0u) << "one restart is within the allowed 1; " << describe(h);
  ASSERT_EQ(h->not_ready().size(), 1u);
  EXPECT_EQ(h->not_ready()[0].to_string(), "perception");
  EXPECT_EQ(h->not_ready_states().at(0), nao::PROCESS_BACKOFF);

  launcher.set(status({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_FAILED, 4}}));
  h = reader.wait([](const nao::RobotHealth& h) { return (h.warnings() & nao::WARN_PROCESS_FAILED) != 0; }, 10s);
  ASSERT_TRUE(h) << describe(reader.last);
  EXPECT_EQ(h->restarts(), 4u);
  EXPECT_EQ(h->restarts_window(), 2u);
  EXPECT_EQ(h->warnings() & kLauncherBits, nao::WARN_RESTARTS | nao::WARN_PROCESS_FAILED) << describe(h);
  const auto n = names(*h);
  EXPECT_TRUE(has(n, "restarts")) << describe(h);
  EXPECT_TRUE(has(n, "process_failed")) << describe(h);
  EXPECT_FALSE(has(n, "launcher_lost"));
  ASSERT_EQ(h->not_ready().size(), 1u);
  EXPECT_EQ(h->not_ready()[0].to_string(), "perception");
  EXPECT_EQ(h->not_ready_states().at(0), nao::PROCESS_FAILED);

  // The launcher goes silent: lost after its 3 s timeout; the process states are no longer
  // claimed, the restarts it reported still count.
  launcher.silence();
  h = reader.wait([](const nao::RobotHealth& h) { return (h.warnings() & nao::WARN_LAUNCHER_LOST) != 0; }, 10s);
  ASSERT_TRUE(h) << describe(reader.last);
  EXPECT_GT(h->launcher_age_s(), 3.f);
  EXPECT_TRUE(has(names(*h), "launcher_lost"));
  EXPECT_EQ(h->warnings() & kLauncherBits, nao::WARN_RESTARTS | nao::WARN_LAUNCHER_LOST) << describe(h);
  EXPECT_TRUE(h->not_ready().empty());
  EXPECT_EQ(h->restarts(), 4u);
  EXPECT_EQ(h->restarts_window(), 2u);

  EXPECT_EQ(health.stop(), 0) << health.err();
}

TEST(HealthLauncher, ABadLauncherParameterStopsItWithTheFileAndKeyNamed)
{
  TempDir overlay("naostack-health-launcher");
  overlay.write("health.yaml", "launcher:\n  timeout_s: 0.5\n");
  Process health({test::bin("naostack-node"), "health", "--overlay", overlay.path().string()},
                 test::dds_env(0, kRobot));
  EXPECT_EQ(health.wait(15s), 1);
  const std::string err = health.err() + health.out();
  EXPECT_NE(err.find("launcher.timeout_s"), std::string::npos) << err;
  EXPECT_NE(err.find("health.yaml"), std::string::npos) << err;
}
