// The launcher end to end: `naostack run` as a process with real naostack-node children on the
// test's DDS domain (loopback). A service killed with SIGKILL is back within 1 s while the others
// keep publishing; the time to all ready is printed; SIGTERM stops everything in reverse order;
// nao/launcher_status reports the restart.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>

#include "nao.h"
#include "services/runtime/clock.hpp"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
using naostack::runtime::now_ns;
using naostack::test::Process;
using namespace std::chrono_literals;
namespace rt = naostack::runtime;

using naostack::test::TempDir;

namespace {

// The launcher logs to stdout and stderr; the tests read both in order.
const naostack::test::Stdio kMerged{.merge_stderr = true};

pid_t pid_in(const std::string& line)
{
  const auto p = line.find("pid ");
  return p == std::string::npos ? 0 : static_cast<pid_t>(std::atoi(line.c_str() + p + 4));
}

}  // namespace

TEST(Launcher, KilledServiceIsBackWithinOneSecondWhileOthersKeepPublishing)
{
  TempDir tmp;
  const std::string robot = "launch" + std::to_string(::getpid());
  // Overlays: the gamecontroller on a free port, a pattern publisher on nao/odometry at 50 Hz.
  tmp.write("ov/gamecontroller.yaml", "port: 0\nsend_returns: false\n");
  tmp.write("ov/topic_pub.yaml", "topics: [nao/odometry]\nrate_hz: 50\n");
  tmp.write("stack.yaml", R"(
stack: launch-test
ready_timeout_s: 10
restart: {initial_backoff_s: 0.1, max_restarts: 3, window_s: 60}
processes:
  - name: gc
    nodes: [gamecontroller]
    overlays: [)" + (tmp.path() / "ov").string() +
                              R"(]
  - name: publisher
    nodes: [topic_pub]
    overlays: [)" + (tmp.path() / "ov").string() +
                              R"(]
  - name: monitor
    exec: naostack-monitor-not-built
    optional: true
)");

  // Watch what arrives, as any consumer would.
  rt::ParticipantOptions po;
  po.robot = robot;
  po.name = "launcher-test";
  rt::Participant part(po);
  std::mutex mu, node_mu;
  std::vector<uint64_t> odometry_ns;
  std::map<uint32_t, std::string> status_pids;  // pid -> service
  nao::LauncherStatus last_launcher;
  bool have_launcher = false;
  rt::TopicCounter c1, c2, c3;
  rt::Subscription<nao::Odometry> odo(
      part, naostack::topics::odometry, "realtime", c1, node_mu,
      [&](const nao::Odometry&, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        odometry_ns.push_back(now_ns());
      },
      "");
  rt::Subscription<nao::ServiceStatus> st(
      part, naostack::topics::service_status, "logging", c2, node_mu,
      [&](const nao::ServiceStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        status_pids[s.pid()] = s.service().to_string();
      },
      "");
  rt::Subscription<nao::LauncherStatus> ls(
      part, naostack::topics::launcher_status, "logging", c3, node_mu,
      [&](const nao::LauncherStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        last_launcher = s;
        have_launcher = true;
      },
      "");

  const std::string bin = naostack::test::bin("naostack");
  Process launcher({bin, "run", (tmp.path() / "stack.yaml").string(), "--robot", robot}, {}, kMerged);
  ASSERT_GE(launcher.wait_for("optional process 'monitor' skipped", 10s), 0) << launcher.out() << " (" << bin << ")";
  const int ready_line = launcher.wait_for("all ready in", 15s);
  ASSERT_GE(ready_line, 0) << launcher.out();
  std::cout << "launcher: " << launcher.line(ready_line).text << "\n";

  const int gc_line = launcher.wait_for("started 'gc' pid", 1s);
  ASSERT_GE(gc_line, 0);
  const pid_t gc_pid = pid_in(launcher.line(gc_line).text);
  const pid_t pub_pid = pid_in(launcher.line(launcher.wait_for("started 'publisher' pid", 1s)).text);
  ASSERT_GT(gc_pid, 0);
  ASSERT_GT(pub_pid, 0);
  {
    // The pids the launcher printed are the ones publishing status.
    std::lock_guard l(mu);
    EXPECT_EQ(status_pids[static_cast<uint32_t>(gc_pid)], "gamecontroller");
    EXPECT_EQ(status_pids[static_cast<uint32_t>(pub_pid)], "topic_pub");
  }

  const size_t before_kill = launcher.line_count();
  const uint64_t t_kill = now_ns();
  ASSERT_EQ(::kill(gc_pid, SIGKILL), 0);
  const int restarted = launcher.wait_for("restarted 'gc' as pid", 2s, before_kill);
  ASSERT_GE(restarted, 0) << launcher.out();
  const double back_s = (launcher.line(restarted).t_ns - t_kill) * 1e-9;
  std::cout << "launcher: SIGKILL to restarted in " << back_s << " s\n";
  EXPECT_LT(back_s, 1.0);
  const pid_t new_pid = pid_in(launcher.line(restarted).text);
  EXPECT_NE(new_pid, gc_pid);
  EXPECT_EQ(::kill(new_pid, 0), 0);
  EXPECT_GE(launcher.wait_for("killed by signal 9", 1s, before_kill), 0);

  // Back means publishing again: status from the new pid, and the launcher calls it ready.
  const int again = launcher.wait_for("'gc' ready again", 5s, before_kill);
  ASSERT_GE(again, 0) << launcher.out();
  std::cout << "launcher: SIGKILL to ready again in " << (launcher.line(again).t_ns - t_kill) * 1e-9 << " s\n";
  // The publisher's samples over at least a second after the kill (a quick restart alone is
  // shorter: 0.4 s, 20 samples, was seen), then our reader may get the new pid's status a moment
  // after the launcher's reader did.
  while (now_ns() < t_kill + 1'000'000'000ull) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (int i = 0; i < 200; ++i) {
    {
      std::lock_guard l(mu);
      if (status_pids.count(static_cast<uint32_t>(new_pid))) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  {
    std::lock_guard l(mu);
    EXPECT_EQ(status_pids[static_cast<uint32_t>(new_pid)], "gamecontroller");
    // The publisher kept publishing at 50 Hz through the kill and restart: no gap over 900 ms
    // (typically 30-45 ms; a restart of it would leave a gap of over 1.2 s; one gap of 600 ms was
    // seen with load average 20 on 2 cores, hence the margin).
    uint64_t max_gap = 0, gap_at = 0, before_gap = 0;
    size_t during = 0;
    for (size_t i = 1; i < odometry_ns.size(); ++i) {
      const uint64_t g = odometry_ns[i] - odometry_ns[i - 1];
      if (odometry_ns[i] < t_kill) {
        before_gap = std::max(before_gap, g);
        continue;
      }
      ++during;
      if (g > max_gap) {
        max_gap = g;
        gap_at = odometry_ns[i - 1];
      }
    }
    std::cout << "launcher: odometry max gap " << max_gap * 1e-6 << " ms starting "
              << (static_cast<double>(gap_at) - static_cast<double>(t_kill)) * 1e-6
              << " ms after the kill; before the kill " << before_gap * 1e-6 << " ms\n";
    EXPECT_GT(during, 20u);
    EXPECT_LT(max_gap, 900'000'000ull) << "odometry gap " << max_gap * 1e-6 << " ms";
  }
  // The launcher's status topic reports the restart.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  {
    std::lock_guard l(mu);
    ASSERT_TRUE(have_launcher);
    EXPECT_EQ(last_launcher.stack().to_string(), "launch-test");
    ASSERT_EQ(last_launcher.processes().size(), 3u);
    EXPECT_EQ(last_launcher.processes()[0].name().to_string(), "gc");
    EXPECT_EQ(last_launcher.processes()[0].restarts(), 1u);
    EXPECT_EQ(last_launcher.processes()[0].last_exit(), -9);
    EXPECT_EQ(last_launcher.processes()[0].state(), nao::PROCESS_READY);
    EXPECT_EQ(last_launcher.processes()[1].restarts(), 0u);
    EXPECT_EQ(last_launcher.processes()[2].state(), nao::PROCESS_MISSING);
    EXPECT_TRUE(last_launcher.all_ready());
  }

  // SIGTERM: reverse order, every child gone, exit 0.
  const size_t before_stop = launcher.line_count();
  launcher.signal(SIGTERM);
  EXPECT_EQ(launcher.wait(15s), 0) << launcher.out();
  const int stop_pub = launcher.wait_for("stopped 'publisher'", 1s, before_stop);
  const int stop_gc = launcher.wait_for("stopped 'gc'", 1s, before_stop);
  ASSERT_GE(stop_pub, 0) << launcher.out();
  ASSERT_GE(stop_gc, 0);
  EXPECT_LT(stop_pub, stop_gc);
  EXPECT_NE(launcher.line(stop_gc).text.find("exit 0"), std::string::npos) << launcher.line(stop_gc).text;
  EXPECT_NE(::kill(new_pid, 0), 0);
  EXPECT_NE(::kill(pub_pid, 0), 0);
}

TEST(Launcher, MissingRequiredEntryFailsBeforeStartingAnything)
{
  TempDir tmp;
  tmp.write("stack.yaml", "stack: bad\nprocesses:\n  - nodes: [no_such_node]\n");
  Process launcher({naostack::test::bin("naostack"), "run", (tmp.path() / "stack.yaml").string()}, {}, kMerged);
  EXPECT_EQ(launcher.wait(10s), 1);
  const auto out = launcher.out();
  EXPECT_NE(out.find("process 'no_such_node': node(s) no_such_node not in this build"), std::string::npos) << out;
  EXPECT_EQ(out.find("started"), std::string::npos) << out;
}

TEST(Launcher, UntilReadyExitsZeroAfterPrintingTheTimeAndReadyTopicWorks)
{
  TempDir tmp;
  tmp.write("ov/gamecontroller.yaml", "port: 0\nsend_returns: false\n");
  tmp.write("ov/topic_pub.yaml", "topics: [nao/odometry]\nrate_hz: 20\n");
  // "waiter" is ready only once a sample arrives on nao/odometry (from the publisher).
  tmp.write("stack.yaml", "stack: quick\nprocesses:\n  - nodes: [gamecontroller]\n    overlays: [" +
                              (tmp.path() / "ov").string() + "]\n  - nodes: [topic_pub]\n    overlays: [" +
                              (tmp.path() / "ov").string() +
                              "]\n  - name: waiter\n    exec: /bin/sleep\n    args: ['30']\n"
                              "    ready: topic\n    ready_topic: nao/odometry\n");
  Process launcher({naostack::test::bin("naostack"), "run", (tmp.path() / "stack.yaml").string(), "--until-ready",
                    "--robot", "quick" + std::to_string(::getpid())},
                   {}, kMerged);
  EXPECT_EQ(launcher.wait(20s), 0) << launcher.out();
  EXPECT_GE(launcher.wait_for("all ready in", 500ms), 0) << launcher.out();
  EXPECT_GE(launcher.wait_for("stopped 'gamecontroller'", 500ms), 0);
  EXPECT_GE(launcher.wait_for("'waiter' ready in", 500ms), 0) << launcher.out();
}

TEST(Launcher, ReadyTopicWithoutPublisherIsReportedAfterTheTimeout)
{
  TempDir tmp;
  tmp.write("stack.yaml",
            "stack: silent\nready_timeout_s: 1.5\nprocesses:\n  - name: waiter\n    exec: /bin/sleep\n"
            "    args: ['30']\n    ready: topic\n    ready_topic: nao/us_obstacles\n");
  Process launcher({naostack::test::bin("naostack"), "run", (tmp.path() / "stack.yaml").string(), "--until-ready",
                    "--robot", "silent" + std::to_string(::getpid())},
                   {}, kMerged);
  EXPECT_EQ(launcher.wait(20s), 1) << launcher.out();
  EXPECT_GE(launcher.wait_for("not all ready after 1.50 s: waiter (starting, nothing on nao/us_obstacles yet)", 500ms),
            0)
      << launcher.out();
}
