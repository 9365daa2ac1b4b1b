// A child process for the integration tests: real fork/exec, its stdout+stderr read line by
// line with arrival times, signals, exit status.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <ctime>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace naostack::test {

inline uint64_t mono_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

class Subprocess {
public:
  struct Line {
    std::string text;
    uint64_t t_ns;
  };

  Subprocess(std::vector<std::string> argv, const std::map<std::string, std::string>& extra_env = {})
  {
    std::vector<std::string> env;
    for (char** e = environ; e && *e; ++e) {
      const std::string kv = *e;
      if (!extra_env.count(kv.substr(0, kv.find('=')))) env.push_back(kv);
    }
    for (const auto& [k, v] : extra_env) env.push_back(k + "=" + v);
    std::vector<char*> a, e;
    for (auto& s : argv) a.push_back(s.data());
    a.push_back(nullptr);
    for (auto& s : env) e.push_back(s.data());
    e.push_back(nullptr);
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      ::execve(a[0], a.data(), e.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] { read_loop(); });
  }
  ~Subprocess()
  {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      wait_exit(5.0);
    }
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  pid_t pid() const { return pid_; }
  void signal(int sig) { ::kill(pid_, sig); }

  // Waits for a line containing `text` (searching from line index `from`); returns its index
  // or -1 on timeout.
  int wait_for(const std::string& text, double timeout_s, size_t from = 0)
  {
    std::unique_lock lock(mu_);
    int found = -1;
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
      for (size_t i = from; i < lines_.size(); ++i) {
        if (lines_[i].text.find(text) != std::string::npos) {
          found = static_cast<int>(i);
          return true;
        }
      }
      return eof_;
    });
    return found;
  }
  Line line(size_t i)
  {
    std::lock_guard lock(mu_);
    return lines_.at(i);
  }
  size_t line_count()
  {
    std::lock_guard lock(mu_);
    return lines_.size();
  }
  std::string output()
  {
    std::lock_guard lock(mu_);
    std::string out;
    for (const auto& l : lines_) out += l.text + "\n";
    return out;
  }
  // Waits for the exit; returns the waitpid status or -1 on timeout.
  int wait_exit(double timeout_s)
  {
    const uint64_t end = mono_ns() + static_cast<uint64_t>(timeout_s * 1e9);
    while (mono_ns() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        status_ = status;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

private:
  void read_loop()
  {
    std::string buf;
    char chunk[4096];
    for (;;) {
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) break;
      buf.append(chunk, static_cast<size_t>(n));
      size_t pos;
      while ((pos = buf.find('\n')) != std::string::npos) {
        std::lock_guard lock(mu_);
        lines_.push_back({buf.substr(0, pos), mono_ns()});
        buf.erase(0, pos + 1);
        cv_.notify_all();
      }
    }
    std::lock_guard lock(mu_);
    if (!buf.empty()) lines_.push_back({buf, mono_ns()});
    eof_ = true;
    cv_.notify_all();
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::thread reader_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Line> lines_;
  bool eof_ = false;
};

}  // namespace naostack::test
