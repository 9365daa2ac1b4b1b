// The launcher's stack file (config/stacks/*.yaml): which processes run, each either a set of
// nodes composed in one naostack-node process or another executable (naostack-sim,
// naostack-monitor), with priority, CPU affinity, parameter overlays and how to tell it is ready.
// Wiring is data (STYLE.md): the same services run standalone or composed by editing this file.
// Plain C++ (yaml-cpp), no DDS.
#pragma once

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace naostack::deploy {

// Names the file and the entry: "config/stacks/sim.yaml: processes[2] (perception): ...".
class StackError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

enum class ReadyKind {
  status,   // every service of the process published nao/service_status with the process's pid
  topic,    // a sample arrived on `ready_topic` after the process started
  started,  // the process is running (executables that publish nothing we can watch)
};

struct RestartPolicy {
  bool enabled = true;
  double initial_backoff_s = 0.1;  // first restart after a crash: "back within 1 s"
  double max_backoff_s = 5.0;
  double backoff_factor = 2.0;
  int max_restarts = 5;  // restart limit within window_s; then the process is failed
  double window_s = 60.0;
  double reset_after_s = 30.0;  // a run this long counts as healthy: backoff starts over
};

struct ProcessSpec {
  std::string name;
  std::vector<std::string> nodes;  // non-empty: a naostack-node process
  // Names the process publishes nao/service_status as (ready: status); the nodes by default,
  // given for executables that host nodes themselves (naostack-sim is node "sim").
  std::vector<std::string> services;
  std::string exec;  // otherwise: an executable (bin dir, then PATH)
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  bool optional = false;    // missing executable/node: skipped with a message
  bool wait_ready = false;  // later processes start only once this one is ready
  ReadyKind ready = ReadyKind::status;
  std::string ready_topic;
  std::vector<int> cpus;              // CPU affinity, empty: any
  int nice = 0;                       // used when realtime_priority is 0
  int realtime_priority = 0;          // SCHED_FIFO 1..99 (needs CAP_SYS_NICE / rtprio limit)
  std::vector<std::string> overlays;  // parameter overlay dirs, ${robot} substituted
  // Participant profile of a naostack-node process: loopback (robot-local) or robot (network,
  // team-facing). Empty: the stack's profile.
  std::string profile;
  RestartPolicy restart;
  double stop_timeout_s = 3.0;  // SIGTERM, then SIGKILL after this
  // Started with SIGINT and SIGTERM blocked (exec keeps the mask): the program collects them
  // itself (sigtimedwait/signalfd), so a stop that comes while it is still being loaded or
  // constructed waits for it instead of killing it half-started. Always for naostack-node
  // processes; for an executable only with `hold_stop_signals: true` (naostack-sim and
  // naostack-monitor do that; a program that does not would never see the signal).
  bool hold_stop_signals = false;
};

struct Stack {
  std::string name;
  std::filesystem::path file;
  std::string robot;                 // DDS partition; empty: NAOSTACK_ROBOT or host name
  std::string profile = "loopback";  // the launcher's and every process's that names none
  int domain = -1;                   // -1: NAOSTACK_DOMAIN or 0
  double ready_timeout_s = 10.0;
  bool game_mode = false;  // no DDS leaves the machine (LaunchOptions::game_mode)
  std::vector<ProcessSpec> processes;
  // Inputs that no process of the stack produces, each with where it comes from (topic -> why):
  // the stack check (test/integration/spine/stack_check_test) requires every other input of
  // every node to have a producer in the stack.
  std::map<std::string, std::string> from_outside;
};

// Loads and validates a stack file; every error names the file, the entry and the key.
Stack load_stack(const std::filesystem::path& file);
Stack parse_stack(const std::string& yaml, const std::string& origin);

// The participant profiles a stack may name, and whether one reaches beyond the machine.
bool known_profile(const std::string& profile);
bool network_profile(const std::string& profile);
// The profile a process runs with: its own, else `stack_default`.
std::string process_profile(const ProcessSpec& p, const std::string& stack_default);

// "${robot}" and "${config}" replaced.
std::string substitute(const std::string& s, const std::string& robot, const std::string& config_dir);

}  // namespace naostack::deploy
