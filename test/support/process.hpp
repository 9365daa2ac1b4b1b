// Test support: real child processes (the services under test run as real processes), temporary
// folders and polling with a deadline. No mocks: tests talk to these processes over DDS, sockets
// and files.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace naostack::test {

// A binary of this build: $NAOSTACK_BIN_DIR/<name>.
std::string bin(const std::string& name);

// This test's DDS domain id plus `offset`: $NAOSTACK_DOMAIN, which naostack_test(... DOMAIN n)
// sets, so tests never see each other. Throws when it is not set (run through ctest).
int domain(int offset = 0);
// The environment of a child process on domain(offset), in the DDS partition of `robot`.
std::map<std::string, std::string> dds_env(int offset, const std::string& robot);

class TempDir {
public:
  explicit TempDir(const std::string& prefix = "naostack-test");
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Writes `content` to <dir>/<name> (folders made as needed); returns that path.
  std::string write(const std::string& name, const std::string& content) const;

private:
  std::filesystem::path path_;
};

// What a Process does with the child's stdin and stderr (stdout is always read line by line).
struct Stdio {
  bool merge_stderr = false;  // stderr into the same lines as stdout (else into err())
  bool feed_stdin = false;    // stdin is a pipe for write_line (else /dev/null)
  // Start it as the launcher starts a program that collects its stop signals itself
  // (deploy/stack.hpp, hold_stop_signals): SIGINT and SIGTERM blocked across exec, so one sent
  // while it is still loading stays pending until the program takes it.
  bool hold_stop_signals = false;
};

// A real child process in its own process group. Its stdout is read by a thread into lines, each
// with the CLOCK_MONOTONIC time it arrived, so a test can wait for a line and time it.
class Process {
public:
  struct Line {
    std::string text;
    uint64_t t_ns;  // runtime::now_ns() when the line arrived
  };

  // Starts argv[0] (a path) with the test's environment plus `env`.
  explicit Process(std::vector<std::string> argv, std::map<std::string, std::string> env = {}, Stdio io = {});
  // stop(), then SIGKILL to what is left of its process group; when the test has failed, the
  // child's stderr and stdout (their last 4 kB) go to the test's stderr.
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  void signal(int sig);
  // Exit code (128 + signal when killed), or -1 if still running after `timeout`. Once it has
  // exited, out() holds all it wrote, unless something it started still holds its stdout 2 s
  // later (then out() has what came until then).
  int wait(std::chrono::milliseconds timeout);
  // SIGTERM and wait; SIGKILL if it does not stop in `grace`.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

  // All stdout so far (with merge_stderr, stderr too), one "\n" after each line.
  std::string out();
  std::string err() const;

  size_t line_count();
  Line line(size_t i);
  // Index of the first line at or after `from` that contains `text`, waiting up to `timeout`
  // for it; -1 when it did not come (or stdout ended without it).
  int wait_for(const std::string& text, std::chrono::milliseconds timeout, size_t from = 0);
  // Reads stdout in order: the next line that starts with `prefix` after the one this returned
  // last, waiting up to `timeout`; "" when none came.
  std::string next_line_starting(const std::string& prefix, std::chrono::milliseconds timeout);
  // A line to the child's stdin (feed_stdin).
  void write_line(const std::string& text);

private:
  void read_loop();

  pid_t pid_ = -1;
  int exit_code_ = -1;
  std::string argv0_;
  bool exited_ = false;
  int out_fd_ = -1;
  int in_fd_ = -1;
  TempDir dir_{"naostack-proc"};
  std::thread reader_;
  std::atomic<bool> closing_{false};
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Line> lines_;
  bool eof_ = false;
  bool output_awaited_ = false;
  size_t cursor_ = 0;  // next_line_starting's position
};

// A TCP port on 127.0.0.1 that nobody listens on right now.
int free_port();

// Polls `cond` every 10 ms until it holds or `timeout` passes.
bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds timeout);

std::string read_file(const std::filesystem::path& p);

// CPU time a process has used so far, user + system (utime + stime of /proc/<pid>/stat), in
// seconds; -1 when the process is gone.
double cpu_seconds(pid_t pid);

}  // namespace naostack::test
