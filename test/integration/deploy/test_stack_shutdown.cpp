// Clean shutdown of the whole sim stack (issue 20): every process of config/stacks/sim.yaml, run
// for real as the launcher runs it (same executables, nodes and signal mask, the test's overlays
// for paths and ports), is stopped with SIGTERM or SIGINT at a seeded random moment from its
// spawn on, so the stops land in exec, in the participant's creation, while the nodes of a
// process construct and while everything runs, in a random order. Every one must exit 0: an
// abort (the seen `tpp.c` assertion, a heap check) or a hang fails the test, naming the process,
// the round, its delay and the signal. Then the same for `naostack run` itself, and a child that
// aborts while it is stopped is reported by the launcher as a crash.
//
// NAOSTACK_SHUTDOWN_SEED picks another seed (printed, so a failure can be replayed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "deploy/stack.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
using naostack::test::Process;
using naostack::test::TempDir;
using namespace std::chrono_literals;

namespace {

constexpr int kRounds = 20;
constexpr int kMaxDelayMs = 3000;  // from the spawn: covers exec, start-up and a running stack

uint32_t seed()
{
  const char* s = std::getenv("NAOSTACK_SHUTDOWN_SEED");
  return s && *s ? static_cast<uint32_t>(std::strtoul(s, nullptr, 10)) : 20u;
}

std::string describe_rc(int rc)
{
  if (rc < 0) return "still running";
  if (rc >= 128) return "killed by signal " + std::to_string(rc - 128) + " (" + strsignal(rc - 128) + ")";
  return "exit " + std::to_string(rc);
}

std::string tail(const std::string& s, size_t n = 3000)
{
  return s.size() > n ? "..." + s.substr(s.size() - n) : s;
}

// The test's overlays: keys of the base files, so the stack runs beside anything else on this
// machine (its own LoLA socket, log folder and ports) and asks for no real-time scheduling.
struct StackFixture {
  TempDir tmp{"naostack-shutdown"};
  fs::path config = std::getenv("NAOSTACK_CONFIG_DIR");
  fs::path overlay = tmp / "overlay";
  std::string robot = "shutdown" + std::to_string(::getpid());
  naostack::deploy::Stack stack = naostack::deploy::load_stack(config / "stacks" / "sim.yaml");
  int monitor_port = naostack::test::free_port();

  StackFixture()
  {
    const std::string lola = (tmp / "robocup").string();
    tmp.write("overlay/sim.yaml", "lola:\n  socket: " + lola + "\n  realtime_priority: 0\n");
    tmp.write("overlay/hal_nao.yaml", "socket_path: " + lola + "\nrealtime_priority: 0\nlock_memory: false\n");
    tmp.write("overlay/logger.yaml", "directory: " + (tmp / "logs").string() + "\nbuffer_mb: 8\n");
    tmp.write("overlay/gamecontroller.yaml", "port: 0\nsend_returns: false\n");
    fs::create_directories(tmp / "logs");
  }

  // What the test adds to an executable's arguments (the monitor's port and protocol file, the
  // simulator's overlay); naostack-node processes get the overlay folder.
  std::vector<std::string> extra_args(const naostack::deploy::ProcessSpec& p) const
  {
    if (p.exec == "naostack-sim") return {"--overlay", overlay.string()};
    if (p.exec == "naostack-monitor") {
      return {"--port", std::to_string(monitor_port), "--protocol", (tmp / "protocol.csv").string()};
    }
    return {};
  }

  // argv as the launcher builds it (deploy/supervisor.cpp, resolve()).
  std::vector<std::string> argv(const naostack::deploy::ProcessSpec& p) const
  {
    std::vector<std::string> a;
    if (!p.nodes.empty()) {
      std::string joined;
      for (const auto& n : p.nodes) joined += (joined.empty() ? "" : ",") + n;
      a = {naostack::test::bin("naostack-node"),
           "--robot",
           robot,
           "--domain",
           std::to_string(naostack::test::domain()),
           "--profile",
           naostack::deploy::process_profile(p, stack.profile),
           "--config-dir",
           config.string(),
           "--overlay",
           overlay.string(),
           joined};
    } else {
      a = {naostack::test::bin(p.exec)};
      for (const auto& x : p.args) a.push_back(naostack::deploy::substitute(x, robot, config.string()));
    }
    for (const auto& x : extra_args(p)) a.push_back(x);
    return a;
  }

  // The stack as a stack file for `naostack run`: the processes of sim.yaml with the test's
  // overlays and arguments, nothing else changed.
  std::string stack_yaml() const
  {
    std::ostringstream y;
    y << "stack: shutdown\nprofile: loopback\nready_timeout_s: 30\nprocesses:\n";
    for (const auto& p : stack.processes) {
      y << "  - name: " << p.name << "\n";
      if (!p.nodes.empty()) {
        y << "    nodes: [";
        for (size_t i = 0; i < p.nodes.size(); ++i) y << (i ? ", " : "") << p.nodes[i];
        y << "]\n    overlays: ['" << overlay.string() << "']\n";
      } else {
        y << "    exec: " << p.exec << "\n    args: [";
        auto args = p.args;
        for (const auto& x : extra_args(p)) args.push_back(x);
        for (size_t i = 0; i < args.size(); ++i) y << (i ? ", " : "") << "'" << args[i] << "'";
        y << "]\n";
        if (!p.services.empty()) {
          y << "    services: [";
          for (size_t i = 0; i < p.services.size(); ++i) y << (i ? ", " : "") << p.services[i];
          y << "]\n";
        }
      }
      if (p.ready == naostack::deploy::ReadyKind::started) y << "    ready: started\n";
      if (p.hold_stop_signals && p.nodes.empty()) y << "    hold_stop_signals: true\n";
      if (p.nice) y << "    nice: " << p.nice << "\n";
    }
    return y.str();
  }
};

}  // namespace

TEST(StackShutdown, SimStackFileStartsItsExecutablesWithTheStopSignalsHeld)
{
  // Without it a stop during exec kills naostack-sim or the monitor by the signal (not exit 0);
  // the check below relies on the launcher's mask, so it must be what the stack file says.
  const StackFixture f;
  for (const auto& p : f.stack.processes) EXPECT_TRUE(p.hold_stop_signals) << p.name;
}

TEST(StackShutdown, EveryProcessOfTheSimStackExitsZeroOnSigtermOrSigintAtARandomMomentOfItsStartUp)
{
  const StackFixture f;
  const uint32_t s = seed();
  std::cout << "seed " << s << " (NAOSTACK_SHUTDOWN_SEED), " << kRounds << " rounds, " << f.stack.processes.size()
            << " processes, stops 0.." << kMaxDelayMs << " ms after each spawn\n";
  std::mt19937 rng(s);
  std::uniform_int_distribution<int> delay_ms(0, kMaxDelayMs);
  std::bernoulli_distribution use_sigint(0.5);
  size_t stops = 0, within_first_50ms = 0;
  std::vector<int> delays_all;
  for (int round = 0; round < kRounds; ++round) {
    struct Run {
      const naostack::deploy::ProcessSpec* spec;
      int delay_ms;
      int sig;
      std::unique_ptr<Process> proc;
      std::chrono::steady_clock::time_point spawned;
    };
    std::vector<Run> runs;
    for (const auto& p : f.stack.processes) {
      Run r{&p, delay_ms(rng), use_sigint(rng) ? SIGINT : SIGTERM, nullptr, {}};
      runs.push_back(std::move(r));
    }
    // Spawned in stack order, as the launcher does, each stopped on its own schedule.
    for (auto& r : runs) {
      r.spawned = std::chrono::steady_clock::now();
      r.proc = std::make_unique<Process>(f.argv(*r.spec),
                                         std::map<std::string, std::string>{{"NAOSTACK_ROBOT", f.robot},
                                                                            {"NAOSTACK_DOMAIN",
                                                                             std::to_string(naostack::test::domain())},
                                                                            {"NAOSTACK_PROCESS", r.spec->name}},
                                         naostack::test::Stdio{.merge_stderr = false,
                                                               .feed_stdin = false,
                                                               .hold_stop_signals = r.spec->hold_stop_signals});
    }
    std::vector<Run*> order;
    for (auto& r : runs) order.push_back(&r);
    std::sort(order.begin(), order.end(), [](const Run* a, const Run* b) {
      return a->spawned + std::chrono::milliseconds(a->delay_ms) < b->spawned + std::chrono::milliseconds(b->delay_ms);
    });
    for (Run* r : order) {
      std::this_thread::sleep_until(r->spawned + std::chrono::milliseconds(r->delay_ms));
      r->proc->signal(r->sig);
      ++stops;
      if (r->delay_ms < 50) ++within_first_50ms;
      delays_all.push_back(r->delay_ms);
    }
    for (auto& r : runs) {
      const int rc = r.proc->wait(15s);
      const std::string what = "round " + std::to_string(round) + ", process '" + r.spec->name + "', " +
                               (r.sig == SIGINT ? "SIGINT" : "SIGTERM") + " " + std::to_string(r.delay_ms) +
                               " ms after its spawn (seed " + std::to_string(s) + ")";
      EXPECT_EQ(rc, 0) << what << ": " << describe_rc(rc) << "\nstderr:\n" << tail(r.proc->err());
      const std::string err = r.proc->err();
      for (const char* bad : {"Assertion", "terminate called", "malloc", "double free", "corrupted"}) {
        EXPECT_EQ(err.find(bad), std::string::npos) << what << ": '" << bad << "' on stderr:\n" << tail(err);
      }
      if (rc < 0) r.proc->stop(1000ms);
    }
    if (::testing::Test::HasFailure()) break;  // the first failing round says it all
  }
  std::sort(delays_all.begin(), delays_all.end());
  std::cout << stops << " stops, " << within_first_50ms << " within 50 ms of the spawn, median delay "
            << (delays_all.empty() ? 0 : delays_all[delays_all.size() / 2]) << " ms\n";
}

TEST(StackShutdown, LauncherStoppedAtARandomMomentExitsZeroAndStopsEveryChildWithExitZero)
{
  const StackFixture f;
  const std::string file = f.tmp.write("stack.yaml", f.stack_yaml());
  std::mt19937 rng(seed() + 1000u);
  std::uniform_int_distribution<int> delay_ms(0, 5000);
  std::bernoulli_distribution use_sigint(0.5);
  const std::regex stopped_line("stopped '([^']+)' \\(pid [0-9]+, ([^)]*\\)?)\\)");
  for (int round = 0; round < 4; ++round) {
    const int d = delay_ms(rng);
    const int sig = use_sigint(rng) ? SIGINT : SIGTERM;
    Process launcher({naostack::test::bin("naostack"), "run", file, "--robot", f.robot + "l", "--domain",
                      std::to_string(naostack::test::domain(1))},
                     {}, naostack::test::Stdio{.merge_stderr = true, .feed_stdin = false, .hold_stop_signals = true});
    std::this_thread::sleep_for(std::chrono::milliseconds(d));
    launcher.signal(sig);
    const int rc = launcher.wait(40s);
    const std::string what = "round " + std::to_string(round) + ": naostack run stopped with " +
                             (sig == SIGINT ? "SIGINT" : "SIGTERM") + " " + std::to_string(d) + " ms after its spawn";
    ASSERT_EQ(rc, 0) << what << ": " << describe_rc(rc) << "\n" << tail(launcher.out(), 6000);
    const std::string out = launcher.out();
    size_t stopped = 0;
    for (auto it = std::sregex_iterator(out.begin(), out.end(), stopped_line); it != std::sregex_iterator(); ++it) {
      ++stopped;
      EXPECT_EQ((*it)[2].str(), "exit 0") << what << ": '" << (*it)[1] << "' " << (*it)[2] << "\n" << tail(out, 6000);
    }
    EXPECT_EQ(out.find("crashed"), std::string::npos) << what << "\n" << tail(out, 6000);
    EXPECT_EQ(out.find("did not stop"), std::string::npos) << what << "\n" << tail(out, 6000);
    // Every process it started, it stopped (the spawn lines against the stop lines).
    size_t started = 0;
    for (size_t pos = 0; (pos = out.find("naostack: started '", pos)) != std::string::npos; ++pos) ++started;
    EXPECT_EQ(stopped, started) << what << "\n" << tail(out, 6000);
    std::cout << what << ": " << started << " processes started and stopped with exit 0\n";
  }
}

TEST(StackShutdown, LauncherReportsAChildThatAbortsWhileStoppingAsACrashAndExitsOne)
{
  TempDir tmp("naostack-shutdown-crash");
  // A child that aborts on SIGTERM, as perception did (issue 20), and a clean one.
  const std::string file = tmp.write("stack.yaml", R"(stack: crash
processes:
  - name: aborter
    exec: /bin/sh
    args: ['-c', 'trap "kill -ABRT \$\$" TERM; while :; do sleep 0.05; done']
    ready: started
  - name: sleeper
    exec: /bin/sleep
    args: ['30']
    ready: started
)");
  Process launcher({naostack::test::bin("naostack"), "run", file, "--robot", "crash" + std::to_string(::getpid())}, {},
                   naostack::test::Stdio{.merge_stderr = true, .feed_stdin = false, .hold_stop_signals = true});
  ASSERT_GE(launcher.wait_for("all ready in", 20s), 0) << launcher.out();
  launcher.signal(SIGTERM);
  EXPECT_EQ(launcher.wait(20s), 1) << launcher.out();
  const std::string out = launcher.out();
  EXPECT_NE(out.find("'aborter' crashed while stopping: killed by signal 6"), std::string::npos) << out;
  // A program without a handler, ended by the SIGTERM it was sent, stopped cleanly.
  EXPECT_NE(out.find("stopped 'sleeper' (pid"), std::string::npos) << out;
  EXPECT_EQ(out.find("'sleeper' crashed"), std::string::npos) << out;
  EXPECT_NE(out.find("1 process(es) did not stop cleanly"), std::string::npos) << out;
}
