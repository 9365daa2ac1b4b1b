// The supervisor with real child processes (/bin/sh): start, readiness, restart with backoff and
// limit, SIGKILL'ed child back quickly, ordered stop. Readiness events are fed as the DDS side
// would (on_service_status with the child's pid).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "deploy/supervisor.hpp"
#include "services/runtime/clock.hpp"

using namespace naostack::deploy;

namespace {

uint64_t now()
{
  return naostack::runtime::now_ns();
}

ProcessSpec sh(const std::string& name, const std::string& script)
{
  ProcessSpec p;
  p.name = name;
  p.exec = "/bin/sh";
  p.args = {"-c", script};
  p.ready = ReadyKind::started;
  return p;
}

Stack stack_of(std::vector<ProcessSpec> ps)
{
  Stack s;
  s.name = "test";
  s.file = "test.yaml";
  s.ready_timeout_s = 10;
  s.processes = std::move(ps);
  return s;
}

LaunchOptions opts()
{
  LaunchOptions o;
  o.robot = "r";
  o.domain = 170;
  o.prefix_output = true;
  return o;
}

// Steps until pred or timeout; returns whether pred held.
template <class P> bool run_until(Supervisor& s, P pred, double timeout_s)
{
  const uint64_t end = now() + static_cast<uint64_t>(timeout_s * 1e9);
  while (now() < end) {
    s.step(now(), 5);
    if (pred()) return true;
  }
  return false;
}

ProcState state_of(const Supervisor& s, const std::string& name)
{
  for (const auto& p : s.snapshot(now())) {
    if (p.name == name) return p.state;
  }
  return ProcState::missing;
}

}  // namespace

TEST(Supervisor, BackoffGrowsGeometricallyAndIsCapped)
{
  RestartPolicy r;
  r.initial_backoff_s = 0.1;
  r.backoff_factor = 2;
  r.max_backoff_s = 0.5;
  EXPECT_DOUBLE_EQ(Supervisor::backoff_s(r, 1), 0.1);
  EXPECT_DOUBLE_EQ(Supervisor::backoff_s(r, 2), 0.2);
  EXPECT_DOUBLE_EQ(Supervisor::backoff_s(r, 3), 0.4);
  EXPECT_DOUBLE_EQ(Supervisor::backoff_s(r, 4), 0.5);
  EXPECT_DOUBLE_EQ(Supervisor::backoff_s(r, 10), 0.5);
}

TEST(Supervisor, StartedProcessesBecomeReadyAndAllReadyIsTimed)
{
  std::ostringstream log;
  Supervisor s(stack_of({sh("a", "exec sleep 30"), sh("b", "exec sleep 30")}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0))
      << log.str();
  EXPECT_GT(s.all_ready_s(), 0.19);  // "started" means alive for 200 ms
  EXPECT_NE(log.str().find("all ready in"), std::string::npos);
  EXPECT_GT(s.pid_of("a"), 0);
  s.stop_all();
  EXPECT_EQ(state_of(s, "a"), ProcState::stopped);
}

TEST(Supervisor, StatusReadinessNeedsEveryServiceWithTheChildsPid)
{
  std::ostringstream log;
  auto p = sh("two", "exec sleep 30");
  p.services = {"x", "y"};
  p.ready = ReadyKind::status;
  Supervisor s(stack_of({p}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.pid_of("two") > 0; }, 2.0));
  const auto pid = static_cast<uint32_t>(s.pid_of("two"));
  s.on_service_status("x", pid, now());
  s.on_service_status("y", pid + 1, now());  // another process's status: not ours
  s.step(now());
  EXPECT_EQ(state_of(s, "two"), ProcState::starting);
  s.on_service_status("y", pid, now());
  s.step(now());
  EXPECT_EQ(state_of(s, "two"), ProcState::ready);
  EXPECT_TRUE(s.all_ready());
}

TEST(Supervisor, SigkilledProcessIsBackWithinOneSecondAndOthersKeepRunning)
{
  std::ostringstream log;
  Supervisor s(stack_of({sh("victim", "exec sleep 30"), sh("other", "exec sleep 30")}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0));
  const pid_t old_pid = s.pid_of("victim");
  const pid_t other = s.pid_of("other");
  const uint64_t t_kill = now();
  ASSERT_EQ(::kill(old_pid, SIGKILL), 0);
  ASSERT_TRUE(run_until(
      s, [&] { return s.pid_of("victim") > 0 && s.pid_of("victim") != old_pid; }, 1.0))
      << log.str();
  const double back_s = (now() - t_kill) * 1e-9;
  EXPECT_LT(back_s, 1.0);
  EXPECT_EQ(s.pid_of("other"), other);
  EXPECT_EQ(::kill(other, 0), 0);
  EXPECT_NE(log.str().find("killed by signal 9"), std::string::npos) << log.str();
  ASSERT_TRUE(run_until(
      s, [&] { return state_of(s, "victim") == ProcState::ready; }, 2.0));
  const auto snap = s.snapshot(now());
  EXPECT_EQ(snap[0].restarts, 1u);
  EXPECT_EQ(snap[0].last_exit, -SIGKILL);
}

TEST(Supervisor, CrashLoopBacksOffThenHitsTheRestartLimit)
{
  std::ostringstream log;
  auto p = sh("crash", "exit 3");
  p.restart.initial_backoff_s = 0.05;
  p.restart.backoff_factor = 2.0;
  p.restart.max_backoff_s = 1.0;
  p.restart.max_restarts = 3;
  p.restart.window_s = 60;
  Supervisor s(stack_of({p, sh("steady", "exec sleep 30")}), opts(), log);
  s.resolve({});
  const uint64_t t0 = now();
  s.start(t0);
  ASSERT_TRUE(run_until(
      s, [&] { return state_of(s, "crash") == ProcState::failed; }, 5.0))
      << log.str();
  // Three restarts waited 0.05 + 0.1 + 0.2 s at least.
  EXPECT_GT((now() - t0) * 1e-9, 0.35);
  const auto snap = s.snapshot(now());
  EXPECT_EQ(snap[0].restarts, 3u);
  EXPECT_EQ(snap[0].last_exit, 3);
  EXPECT_NE(snap[0].message.find("restart limit"), std::string::npos);
  EXPECT_NE(log.str().find("restart 1 in 0.05 s"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("restart 2 in 0.10 s"), std::string::npos);
  EXPECT_NE(log.str().find("restart 3 in 0.20 s"), std::string::npos);
  EXPECT_NE(log.str().find("restart limit 3"), std::string::npos);
  // The failed process is not restarted again; the steady one is untouched.
  const pid_t steady = s.pid_of("steady");
  run_until(
      s, [] { return false; }, 0.3);
  EXPECT_EQ(state_of(s, "crash"), ProcState::failed);
  EXPECT_EQ(s.pid_of("steady"), steady);
  EXPECT_FALSE(s.all_ready());
}

TEST(Supervisor, StopsInReverseOrderAndKillsWhatIgnoresSigterm)
{
  std::ostringstream log;
  auto stubborn = sh("stubborn", "trap '' TERM; while true; do sleep 0.05; done");
  stubborn.stop_timeout_s = 0.3;
  Supervisor s(stack_of({sh("first", "exec sleep 30"), stubborn, sh("last", "exec sleep 30")}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0));
  const pid_t pids[3] = {s.pid_of("first"), s.pid_of("stubborn"), s.pid_of("last")};
  s.stop_all();
  const std::string l = log.str();
  const auto p_last = l.find("stopped 'last'");
  const auto p_stub = l.find("stopped 'stubborn'");
  const auto p_first = l.find("stopped 'first'");
  ASSERT_NE(p_last, std::string::npos) << l;
  ASSERT_NE(p_stub, std::string::npos);
  ASSERT_NE(p_first, std::string::npos);
  EXPECT_LT(p_last, p_stub);
  EXPECT_LT(p_stub, p_first);
  EXPECT_NE(l.find("'stubborn' did not stop within 0.30 s, SIGKILL"), std::string::npos) << l;
  for (pid_t p : pids) EXPECT_NE(::kill(p, 0), 0) << "pid " << p << " still there";
}

TEST(Supervisor, WaitReadyHoldsBackLaterProcesses)
{
  std::ostringstream log;
  auto gate = sh("gate", "exec sleep 30");
  gate.ready = ReadyKind::status;
  gate.services = {"gate"};
  gate.wait_ready = true;
  Supervisor s(stack_of({gate, sh("after", "exec sleep 30")}), opts(), log);
  s.resolve({});
  s.start(now());
  run_until(
      s, [] { return false; }, 0.3);
  EXPECT_EQ(s.pid_of("after"), 0);
  s.on_service_status("gate", static_cast<uint32_t>(s.pid_of("gate")), now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.pid_of("after") > 0; }, 1.0));
}

TEST(Supervisor, MissingOptionalEntryIsSkippedWithAMessage)
{
  std::ostringstream log;
  ProcessSpec monitor;
  monitor.name = "monitor";
  monitor.exec = "naostack-no-such-binary";
  monitor.ready = ReadyKind::started;
  monitor.optional = true;
  ProcessSpec nodes;
  nodes.name = "perception";
  nodes.nodes = {"known", "unknown"};
  nodes.services = nodes.nodes;
  nodes.optional = true;
  LaunchOptions o = opts();
  o.bin_dir = "/bin";  // /bin/naostack-node does not exist either
  Supervisor s(stack_of({sh("a", "exec sleep 30"), monitor, nodes}), o, log);
  s.resolve({"known"});
  EXPECT_NE(log.str().find("optional process 'monitor' skipped: naostack-no-such-binary not found"), std::string::npos)
      << log.str();
  EXPECT_NE(log.str().find("optional process 'perception' skipped: naostack-node not found"), std::string::npos);
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0));
  EXPECT_EQ(state_of(s, "monitor"), ProcState::missing);
  EXPECT_EQ(state_of(s, "perception"), ProcState::missing);
}

TEST(Supervisor, MissingRequiredEntryIsAnErrorNamingIt)
{
  std::ostringstream log;
  ProcessSpec p;
  p.name = "perception";
  p.nodes = {"field_boundary"};
  p.services = p.nodes;
  Supervisor s(stack_of({p}), opts(), log);
  try {
    s.resolve({"health"});
    FAIL() << "no error";
  } catch (const StackError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("process 'perception'"), std::string::npos) << w;
    EXPECT_NE(w.find("optional: true"), std::string::npos) << w;
  }
}

TEST(Supervisor, ChildGetsRobotDomainAndEntryEnvironment)
{
  char tmpl[] = "/tmp/naostack-sup-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string out = std::string(tmpl) + "/env";
  auto p =
      sh("envdump", "echo \"$NAOSTACK_ROBOT $NAOSTACK_DOMAIN $EXTRA $NAOSTACK_PROCESS\" > " + out + "; exec sleep 30");
  p.env["EXTRA"] = "x-${robot}";
  std::ostringstream log;
  Supervisor s(stack_of({p}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0));
  run_until(
      s, [&] { return std::filesystem::exists(out) && std::filesystem::file_size(out) > 0; }, 1.0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "r 170 x-r envdump");
  s.stop_all();
  std::filesystem::remove_all(tmpl);
}

TEST(Supervisor, AppliesCpuAffinityAndNiceToTheChild)
{
  char tmpl[] = "/tmp/naostack-sup-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string out = std::string(tmpl) + "/sched";
  // The child reports what the kernel says about itself.
  auto p = sh("pinned", "grep Cpus_allowed_list /proc/self/status | tr -d ' \\t' > " + out +
                            "; cut -d' ' -f19 /proc/self/stat >> " + out + "; exec sleep 30");
  p.cpus = {0};
  p.nice = 7;
  std::ostringstream log;
  Supervisor s(stack_of({p}), opts(), log);
  s.resolve({});
  s.start(now());
  ASSERT_TRUE(run_until(
      s, [&] { return s.all_ready(); }, 3.0));
  run_until(
      s, [&] { return std::filesystem::exists(out) && std::filesystem::file_size(out) > 20; }, 1.0);
  std::ifstream in(out);
  std::string cpus, nice;
  std::getline(in, cpus);
  std::getline(in, nice);
  EXPECT_EQ(cpus, "Cpus_allowed_list:0");
  EXPECT_EQ(nice, "7");
  s.stop_all();
  std::filesystem::remove_all(tmpl);
}
