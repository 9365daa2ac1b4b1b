// Child processes for integration tests: start a binary, read its stdout lines, signal it, reap it.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace naostack::testing {

inline std::string bin_dir()
{
  const char* d = std::getenv("NAOSTACK_BIN_DIR");
  return d && *d ? d : ".";
}

class Process {
public:
  // Runs argv[0] (a path) with the rest as arguments; stdout is piped to us when capture (stderr
  // too with merge_stderr, else it stays the test's), stdin when feed.
  explicit Process(std::vector<std::string> argv, bool capture = true, bool feed = false, bool merge_stderr = false)
  {
    int out[2] = {-1, -1}, in[2] = {-1, -1};
    if (capture && pipe(out) != 0) throw std::runtime_error("pipe");
    if (feed && pipe(in) != 0) throw std::runtime_error("pipe");
    // Built before fork(): the test has DDS threads, so the child may only call
    // async-signal-safe functions until execv (an allocation there can deadlock).
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    sigset_t none;
    sigemptyset(&none);
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork");
    if (pid_ == 0) {
      // Our own process group, so a kill reaches everything the child starts (chromium).
      setpgid(0, 0);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      if (capture) {
        dup2(out[1], 1);
        if (merge_stderr) dup2(out[1], 2);
        close(out[0]);
        close(out[1]);
      }
      if (feed) {
        dup2(in[0], 0);
        close(in[0]);
        close(in[1]);
      }
      execv(args[0], args.data());
      _exit(127);
    }
    setpgid(pid_, pid_);
    if (capture) {
      close(out[1]);
      out_ = out[0];
      fcntl(out_, F_SETFL, O_NONBLOCK);
    }
    if (feed) {
      close(in[0]);
      in_ = in[1];
    }
  }
  ~Process()
  {
    stop(SIGKILL);
    if (out_ >= 0) close(out_);
    if (in_ >= 0) close(in_);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running()
  {
    if (pid_ <= 0) return false;
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      status_ = st;
      pid_ = -1;
      return false;
    }
    return true;
  }
  // Sends sig to the process group and waits for the exit (up to timeout); the exit status.
  int stop(int sig = SIGTERM, int timeout_ms = 10000)
  {
    if (pid_ <= 0) return status_;
    kill(-pid_, sig);
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      if (!running()) return status_;
      usleep(10000);
    }
    kill(-pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
    pid_ = -1;
    return status_;
  }
  // The next stdout line, or "" after timeout / end of output.
  std::string line(int timeout_ms)
  {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (true) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return l;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0 || out_ < 0) return "";
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char b[4096];
      const ssize_t n = read(out_, b, sizeof b);
      if (n <= 0) {
        if (n == 0) return "";
        continue;
      }
      buf_.append(b, static_cast<size_t>(n));
    }
  }
  // Waits for a line starting with prefix; returns it ("" on timeout).
  std::string wait_for(const std::string& prefix, int timeout_ms)
  {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      std::string l = line(static_cast<int>(left.count()));
      if (l.rfind(prefix, 0) == 0) return l;
      if (l.empty() && !running()) return "";
    }
    return "";
  }
  void write_line(const std::string& s)
  {
    const std::string l = s + "\n";
    if (in_ >= 0 && ::write(in_, l.data(), l.size()) < 0) {
    }
  }

private:
  pid_t pid_ = -1;
  int status_ = 0;
  int out_ = -1;
  int in_ = -1;
  std::string buf_;
};

// A TCP port on 127.0.0.1 nobody listens on right now.
inline int free_port()
{
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (fd >= 0) close(fd);
    throw std::runtime_error("no free port");
  }
  close(fd);
  return ntohs(a.sin_port);
}

}  // namespace naostack::testing
