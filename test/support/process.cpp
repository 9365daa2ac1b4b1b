#include "test/support/process.hpp"

#include "services/runtime/clock.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naostack::test {

std::string bin(const std::string& name)
{
  const char* dir = std::getenv("NAOSTACK_BIN_DIR");
  if (!dir || !*dir) throw std::runtime_error("NAOSTACK_BIN_DIR is not set (run the test through ctest)");
  return std::string(dir) + "/" + name;
}

int domain(int offset)
{
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  if (!d || !*d) throw std::runtime_error("NAOSTACK_DOMAIN is not set (run the test through ctest)");
  return std::atoi(d) + offset;
}

std::map<std::string, std::string> dds_env(int offset, const std::string& robot)
{
  return {{"NAOSTACK_DOMAIN", std::to_string(domain(offset))}, {"NAOSTACK_ROBOT", robot}};
}

TempDir::TempDir(const std::string& prefix)
{
  std::string templ = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  path_ = templ;
}

TempDir::~TempDir()
{
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& content) const
{
  const auto file = path_ / name;
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  out << content;
  if (!out.flush()) throw std::runtime_error("TempDir::write: cannot write " + file.string());
  return file.string();
}

Process::Process(std::vector<std::string> argv, std::map<std::string, std::string> env, Stdio io)
{
  if (argv.empty()) throw std::invalid_argument("Process: no program to run (empty argv)");
  argv0_ = argv[0];
  const std::string err = (dir_ / "stderr").string();
  // Everything the child needs is built before fork(): the test has DDS threads, so between
  // fork() and exec() the child may only call async-signal-safe functions (no malloc, no setenv).
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (!env.count(kv.substr(0, kv.find('=')))) env_strings.push_back(kv);
  }
  for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  if (io.merge_stderr) dir_.write("stderr", "");
  // A write to a child that is gone is an error write_line reports, not a SIGPIPE that ends the
  // test; the child gets the default back before exec.
  static const bool sigpipe_ignored = [] { return ::signal(SIGPIPE, SIG_IGN) != SIG_ERR; }();
  (void)sigpipe_ignored;
  // Close-on-exec, so no other child started meanwhile holds our ends open.
  int out[2] = {-1, -1}, in[2] = {-1, -1};
  auto close_pipes = [&] {
    for (const int fd : {out[0], out[1], in[0], in[1]})
      if (fd >= 0) close(fd);
  };
  if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  if (io.feed_stdin && pipe2(in, O_CLOEXEC) != 0) {
    close_pipes();
    throw std::runtime_error("pipe2 failed");
  }
  sigset_t child_mask;
  sigemptyset(&child_mask);
  if (io.hold_stop_signals) {
    sigaddset(&child_mask, SIGINT);
    sigaddset(&child_mask, SIGTERM);
  }
  // Held from the fork on, not only from the child's sigprocmask: a stop sent right after fork()
  // returns must not find the child with the test's mask.
  sigset_t before;
  if (io.hold_stop_signals) pthread_sigmask(SIG_BLOCK, &child_mask, &before);
  pid_ = fork();
  if (io.hold_stop_signals && pid_ != 0) pthread_sigmask(SIG_SETMASK, &before, nullptr);
  if (pid_ < 0) {
    close_pipes();
    throw std::runtime_error("fork failed");
  }
  if (pid_ == 0) {
    // Its own process group, so the destructor reaches what it starts (a browser, services).
    setpgid(0, 0);
    const int e = io.merge_stderr ? out[1] : open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int stdin_fd = io.feed_stdin ? in[0] : open("/dev/null", O_RDONLY);
    dup2(out[1], 1);
    dup2(e, 2);
    dup2(stdin_fd, 0);
    // Unblock what the test may have blocked, so the child gets SIGTERM (or hold the two stop
    // signals for a program that collects them, as the launcher does).
    sigprocmask(SIG_SETMASK, &child_mask, nullptr);
    ::signal(SIGPIPE, SIG_DFL);
    execve(args[0], args.data(), envp.data());
    _exit(127);
  }
  setpgid(pid_, pid_);
  close(out[1]);
  out_fd_ = out[0];
  fcntl(out_fd_, F_SETFL, O_NONBLOCK);
  if (io.feed_stdin) {
    close(in[0]);
    in_fd_ = in[1];
  }
  try {
    reader_ = std::thread([this] { read_loop(); });
  } catch (...) {
    ::kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    close(out_fd_);
    if (in_fd_ >= 0) close(in_fd_);
    throw;
  }
}

Process::~Process()
{
  if (!exited_) stop();
  if (exited_) {
    // running() leaves the child a zombie, so neither its pid nor its process group can have been
    // reused: what it started and left behind in the group is killed, then the child is reaped.
    ::kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (::testing::Test::HasFailure()) {
    // The test failed: what the child said is the first thing to read, and it goes with dir_.
    auto tail = [](const std::string& text) {
      return text.size() > 4000 ? "..." + text.substr(text.size() - 4000) : text;
    };
    std::cerr << "[process " << argv0_ << ", pid " << pid_ << "] stderr:\n"
              << tail(err()) << "[stdout]\n"
              << tail(out());
  }
  closing_ = true;
  reader_.join();
  close(out_fd_);
  if (in_fd_ >= 0) close(in_fd_);
}

void Process::read_loop()
{
  std::string buf;
  size_t scanned = 0;
  char chunk[4096];
  for (;;) {
    pollfd p{out_fd_, POLLIN, 0};
    // A grandchild may hold stdout open after the child is gone: the destructor's closing_
    // ends the loop then, after what is already in the pipe has been read.
    const bool closing = closing_;
    if (!closing && poll(&p, 1, 50) == 0) continue;
    const ssize_t n = read(out_fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n > 0) {
      buf.append(chunk, static_cast<size_t>(n));
      std::lock_guard lock(mu_);
      size_t pos;
      while ((pos = buf.find('\n', scanned)) != std::string::npos) {
        lines_.push_back({buf.substr(0, pos), runtime::now_ns()});
        buf.erase(0, pos + 1);
        scanned = 0;
      }
      scanned = buf.size();  // a long line is searched once, not again with every chunk
      cv_.notify_all();
      continue;
    }
    if (n < 0 && errno == EAGAIN && !closing) continue;
    break;  // end of output, or closing with nothing left to read
  }
  std::lock_guard lock(mu_);
  if (!buf.empty()) lines_.push_back({buf, runtime::now_ns()});
  eof_ = true;
  cv_.notify_all();
}

bool Process::running()
{
  if (exited_) return false;
  // WNOWAIT: seen, not reaped (the destructor reaps; see there).
  siginfo_t info{};
  if (waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid_) {
    exited_ = true;
    exit_code_ = info.si_code == CLD_EXITED ? info.si_status : 128 + info.si_status;
  }
  return !exited_;
}

void Process::signal(int sig)
{
  if (!exited_) ::kill(pid_, sig);
}

int Process::wait(std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!output_awaited_) {
    // What it wrote before it exited is in the pipe: out() has all of it once wait() returns
    // (bounded, once, in case something it started still holds stdout open).
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, std::chrono::seconds(2), [&] { return eof_; });
    output_awaited_ = true;
  }
  return exit_code_;
}

int Process::stop(std::chrono::milliseconds grace)
{
  signal(SIGTERM);
  int rc = wait(grace);
  if (rc < 0) {
    signal(SIGKILL);
    rc = wait(std::chrono::milliseconds(5000));
  }
  return rc;
}

std::string Process::out()
{
  std::lock_guard lock(mu_);
  std::string text;
  for (const auto& l : lines_) text += l.text + "\n";
  return text;
}

std::string Process::err() const
{
  return read_file(dir_ / "stderr");
}

size_t Process::line_count()
{
  std::lock_guard lock(mu_);
  return lines_.size();
}

Process::Line Process::line(size_t i)
{
  std::lock_guard lock(mu_);
  return lines_.at(i);
}

int Process::wait_for(const std::string& text, std::chrono::milliseconds timeout, size_t from)
{
  std::unique_lock lock(mu_);
  int found = -1;
  cv_.wait_for(lock, timeout, [&] {
    for (size_t i = from; i < lines_.size(); ++i) {
      if (lines_[i].text.find(text) != std::string::npos) {
        found = static_cast<int>(i);
        return true;
      }
    }
    from = std::max(from, lines_.size());
    return eof_;
  });
  return found;
}

std::string Process::next_line_starting(const std::string& prefix, std::chrono::milliseconds timeout)
{
  std::unique_lock lock(mu_);
  std::string found;
  const bool ok = cv_.wait_for(lock, timeout, [&] {
    for (; cursor_ < lines_.size(); ++cursor_) {
      if (lines_[cursor_].text.rfind(prefix, 0) == 0) {
        found = lines_[cursor_++].text;
        return true;
      }
    }
    return eof_;
  });
  return ok ? found : std::string();
}

void Process::write_line(const std::string& text)
{
  if (in_fd_ < 0) throw std::logic_error("write_line: the process was started without feed_stdin");
  const std::string l = text + "\n";
  if (::write(in_fd_, l.data(), l.size()) != static_cast<ssize_t>(l.size()))
    throw std::runtime_error("write_line: the child's stdin is closed");
}

int free_port()
{
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  const bool ok = fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  if (fd >= 0) close(fd);
  if (!ok) throw std::runtime_error("free_port: no free TCP port on 127.0.0.1");
  return ntohs(a.sin_port);
}

bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::string read_file(const std::filesystem::path& p)
{
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double cpu_seconds(pid_t pid)
{
  const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
  // The command name (field 2) may hold spaces and parentheses: fields are counted after its ')'.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream in(stat.substr(close + 1));
  std::string field;
  unsigned long long ticks = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {
    if (i >= 14) ticks += std::stoull(field);  // 14 utime, 15 stime
  }
  return static_cast<double>(ticks) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace naostack::test
