// The launcher's process supervisor: starts the processes of a stack, tells when each is ready,
// restarts a crashed one with exponential backoff up to a limit, and stops all of them in reverse
// order. Plain POSIX (fork/exec, waitpid, pipes), no DDS: readiness events come in through
// on_service_status() / on_topic_sample() from whoever watches the topics (launcher_dds.hpp).
// Single-threaded: every method is called from the launcher's main loop.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <iosfwd>
#include <set>
#include <string>
#include <vector>

#include "deploy/stack.hpp"

namespace naostack::deploy {

enum class ProcState : uint8_t { stopped = 0, starting = 1, ready = 2, backoff = 3, failed = 4, missing = 5 };
const char* to_string(ProcState s);

struct LaunchOptions {
  std::filesystem::path bin_dir;     // naostack-node and the stack's executables; then PATH
  std::filesystem::path config_dir;  // passed to children as NAOSTACK_CONFIG_DIR
  std::string robot;
  int domain = 0;
  std::string profile = "loopback";
  bool prefix_output = true;  // children's output as "[name] line" on our stderr
  // Game mode (issue 18, SPL rules): no DDS leaves the robot. Every naostack-node process runs
  // on the loopback profile whatever it names, and every child gets NAOSTACK_GAME_MODE=1 (the
  // monitor then listens to team messages only).
  bool game_mode = false;
};

// One supervised process as the status topic shows it.
struct ProcessInfo {
  std::string name;
  std::string nodes;
  pid_t pid = 0;
  ProcState state = ProcState::stopped;
  uint32_t restarts = 0;
  int last_exit = 0;  // exit code, or -signal
  double uptime_s = 0;
  double ready_s = 0;   // start to ready of the current run
  std::string message;  // why missing / failed
};

class Supervisor {
public:
  Supervisor(const Stack& stack, const LaunchOptions& options, std::ostream& log);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Finds executables and checks node names against `known_nodes` (naostack-node --list).
  // A missing optional entry (or optional node of an entry) is skipped with a message; a missing
  // required one throws StackError naming it. Call once before start().
  void resolve(const std::set<std::string>& known_nodes);
  // Starts the launch clock; processes are spawned by step().
  void start(uint64_t now_ns);
  // Reaps exited children, restarts them when their backoff is over, spawns processes not yet
  // started (respecting wait_ready), reads their output. Waits at most timeout_ms for output;
  // also returns early when `wake_fd` (>= 0) is readable.
  void step(uint64_t now_ns, int timeout_ms = 0, int wake_fd = -1);
  // Readiness events.
  void on_service_status(const std::string& service, uint32_t pid, uint64_t now_ns);
  void on_topic_sample(const std::string& topic, uint64_t now_ns);

  bool all_ready() const;
  // Launch to all ready, 0 until then.
  double all_ready_s() const { return all_ready_s_; }
  // Sends SIGTERM to each running process in reverse start order, waits up to its
  // stop_timeout_s, then SIGKILL. Blocks until every child is gone. Returns how many did not
  // stop cleanly (SIGKILLed, crashed by another signal such as SIGABRT, or a non-zero exit),
  // each named in the log.
  int stop_all();

  std::vector<ProcessInfo> snapshot(uint64_t now_ns) const;
  // Topics some process is waiting on (ready: topic).
  std::set<std::string> ready_topics() const;
  const Stack& stack() const { return stack_; }
  pid_t pid_of(const std::string& name) const;

  // Backoff before the n-th consecutive restart (n >= 1): initial * factor^(n-1), capped.
  static double backoff_s(const RestartPolicy& r, int n);

private:
  struct Proc {
    ProcessSpec spec;
    std::vector<std::string> argv;
    std::vector<std::string> env;  // NAME=value, complete environment
    std::string missing;
    pid_t pid = 0;
    ProcState state = ProcState::stopped;
    bool ever_started = false;
    uint64_t start_ns = 0;
    uint64_t ready_ns = 0;
    uint64_t restart_at_ns = 0;
    uint32_t restarts = 0;
    int consecutive = 0;
    std::deque<uint64_t> restart_times;
    int last_exit = 0;
    std::string message;
    std::set<std::string> ready_nodes;
    int out_fd = -1;
    std::string out_buf;
  };
  void spawn(Proc& p, uint64_t now_ns);
  void on_exit(Proc& p, int status, uint64_t now_ns);
  void mark_ready(Proc& p, uint64_t now_ns);
  void drain(Proc& p, bool all);
  void check_all_ready(uint64_t now_ns);

  Stack stack_;
  LaunchOptions options_;
  std::ostream& log_;
  std::vector<Proc> procs_;
  uint64_t t0_ns_ = 0;
  double all_ready_s_ = 0;
  bool timeout_reported_ = false;
  bool stopping_ = false;
};

// Where an executable is: `name` if it has a '/', else bin_dir/name, else PATH. Empty if absent.
std::filesystem::path find_executable(const std::string& name, const std::filesystem::path& bin_dir);
// Human text of a waitpid status: "exit 1", "killed by signal 9 (Killed)".
std::string describe_exit(int status);

}  // namespace naostack::deploy
