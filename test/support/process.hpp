// Test support: real child processes (the services under test run as real processes), temporary
// folders and polling with a deadline. No mocks: tests talk to these processes over DDS, sockets
// and files.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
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
  void write(const std::string& name, const std::string& content) const;

private:
  std::filesystem::path path_;
};

class Process {
public:
  // Starts argv[0] (a path) with the test's environment plus `env`; stdout and stderr go to files.
  explicit Process(std::vector<std::string> argv, std::map<std::string, std::string> env = {});
  ~Process();  // SIGTERM, then SIGKILL after 3 s
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  void signal(int sig);
  // Exit code (128 + signal when killed), or -1 if still running after `timeout`.
  int wait(std::chrono::milliseconds timeout);
  // SIGTERM and wait; SIGKILL if it does not stop in `grace`.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  std::string out() const;
  std::string err() const;

private:
  pid_t pid_ = -1;
  int status_ = -1;
  bool exited_ = false;
  TempDir dir_{"naostack-proc"};
};

// Polls `cond` every 10 ms until it holds or `timeout` passes.
bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds timeout);

std::string read_file(const std::filesystem::path& p);

}  // namespace naostack::test
