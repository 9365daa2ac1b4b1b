#include "deploy/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <ostream>
#include <sstream>
#include <thread>

#include "services/runtime/clock.hpp"

extern char** environ;

namespace naostack::deploy {

namespace {

std::string secs(double s)
{
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << s << " s";
  return o.str();
}

// Async-signal-safe write of a C string (between fork and exec).
void say(int fd, const char* s)
{
  (void)!::write(fd, s, std::strlen(s));
}

}  // namespace

const char* to_string(ProcState s)
{
  switch (s) {
    case ProcState::stopped:
      return "stopped";
    case ProcState::starting:
      return "starting";
    case ProcState::ready:
      return "ready";
    case ProcState::backoff:
      return "backoff";
    case ProcState::failed:
      return "failed";
    case ProcState::missing:
      return "missing";
  }
  return "?";
}

std::filesystem::path find_executable(const std::string& name, const std::filesystem::path& bin_dir)
{
  auto ok = [](const std::filesystem::path& p) {
    return ::access(p.c_str(), X_OK) == 0 && !std::filesystem::is_directory(p);
  };
  if (name.find('/') != std::string::npos) return ok(name) ? std::filesystem::path(name) : std::filesystem::path();
  if (!bin_dir.empty() && ok(bin_dir / name)) return bin_dir / name;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (!dir.empty() && ok(std::filesystem::path(dir) / name)) return std::filesystem::path(dir) / name;
  }
  return {};
}

std::string describe_exit(int status)
{
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = strsignal(sig);
    return "killed by signal " + std::to_string(sig) + (name ? std::string(" (") + name + ")" : "");
  }
  return "status " + std::to_string(status);
}

double Supervisor::backoff_s(const RestartPolicy& r, int n)
{
  const double b = r.initial_backoff_s * std::pow(r.backoff_factor, std::max(0, n - 1));
  return std::min(b, r.max_backoff_s);
}

Supervisor::Supervisor(const Stack& stack, const LaunchOptions& options, std::ostream& log)
    : stack_(stack), options_(options), log_(log)
{
  for (const auto& spec : stack_.processes) {
    Proc p;
    p.spec = spec;
    procs_.push_back(std::move(p));
  }
}

Supervisor::~Supervisor()
{
  // Never leave children behind, whatever happened to the caller.
  bool any = false;
  for (auto& p : procs_) any = any || p.pid > 0;
  if (any) stop_all();
  for (auto& p : procs_) {
    if (p.out_fd >= 0) ::close(p.out_fd);
  }
}

void Supervisor::resolve(const std::set<std::string>& known_nodes)
{
  for (auto& p : procs_) {
    const auto& s = p.spec;
    std::string why;
    std::filesystem::path exe;
    std::vector<std::string> nodes;
    if (!s.nodes.empty()) {
      exe = find_executable("naostack-node", options_.bin_dir);
      if (exe.empty()) why = "naostack-node not found in " + options_.bin_dir.string() + " or PATH";
      std::vector<std::string> absent;
      for (const auto& n : s.nodes) {
        if (known_nodes.count(n))
          nodes.push_back(n);
        else
          absent.push_back(n);
      }
      if (why.empty() && !absent.empty()) {
        std::string list;
        for (const auto& a : absent) list += (list.empty() ? "" : ", ") + a;
        if (!s.optional || nodes.empty()) {
          why = "node(s) " + list + " not in this build (naostack-node --list)";
        } else {
          log_ << "naostack: optional process '" << s.name << "': node(s) " << list
               << " not in this build, running the others\n";
        }
      }
    } else {
      exe = find_executable(s.exec, options_.bin_dir);
      if (exe.empty()) why = s.exec + " not found in " + options_.bin_dir.string() + " or PATH";
    }
    if (!why.empty()) {
      if (!s.optional) {
        throw StackError(stack_.file.string() + ": process '" + s.name + "': " + why +
                         " (mark it optional: true to run the stack without it)");
      }
      p.state = ProcState::missing;
      p.missing = why;
      p.message = "optional, skipped: " + why;
      log_ << "naostack: optional process '" << s.name << "' skipped: " << why << "\n";
      continue;
    }
    const std::string cfg = options_.config_dir.string();
    p.argv.push_back(exe.string());
    if (!nodes.empty()) {
      p.argv.insert(p.argv.end(),
                    {"--robot", options_.robot, "--domain", std::to_string(options_.domain), "--profile",
                     options_.game_mode ? std::string("loopback") : process_profile(s, options_.profile)});
      if (!cfg.empty()) p.argv.insert(p.argv.end(), {"--config-dir", cfg});
      for (const auto& o : s.overlays) {
        std::filesystem::path dir = substitute(o, options_.robot, cfg);
        if (dir.is_relative() && !cfg.empty()) dir = options_.config_dir / dir;
        // A robot without an overlay folder simply has no overrides.
        if (std::filesystem::is_directory(dir)) p.argv.insert(p.argv.end(), {"--overlay", dir.string()});
      }
      std::string joined;
      for (const auto& n : nodes) joined += (joined.empty() ? "" : ",") + n;
      p.argv.push_back(joined);
      // Dropped optional nodes are not waited for.
      std::vector<std::string> services;
      for (const auto& sv : p.spec.services) {
        if (std::find(s.nodes.begin(), s.nodes.end(), sv) == s.nodes.end() ||
            std::find(nodes.begin(), nodes.end(), sv) != nodes.end()) {
          services.push_back(sv);
        }
      }
      p.spec.services = services;
      p.spec.nodes = nodes;
    }
    for (const auto& a : s.args) p.argv.push_back(substitute(a, options_.robot, cfg));
    // Environment: ours, then what every naostack process reads, then the entry's own.
    std::map<std::string, std::string> env;
    for (char** e = environ; e && *e; ++e) {
      const std::string kv = *e;
      const auto eq = kv.find('=');
      if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    env["NAOSTACK_ROBOT"] = options_.robot;
    env["NAOSTACK_DOMAIN"] = std::to_string(options_.domain);
    if (!cfg.empty()) {
      env["NAOSTACK_CONFIG_DIR"] = cfg;
      if (!env.count("FASTRTPS_DEFAULT_PROFILES_FILE")) {
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = (options_.config_dir / "qos" / "naostack.xml").string();
      }
    }
    env["NAOSTACK_PROCESS"] = s.name;
    if (options_.game_mode) env["NAOSTACK_GAME_MODE"] = "1";
    for (const auto& [k, v] : s.env) env[k] = substitute(v, options_.robot, cfg);
    for (const auto& [k, v] : env) p.env.push_back(k + "=" + v);
  }
}

void Supervisor::start(uint64_t now_ns)
{
  t0_ns_ = now_ns;
}

void Supervisor::spawn(Proc& p, uint64_t now_ns)
{
  const auto& s = p.spec;
  // Everything the child needs is prepared here: between fork and exec only async-signal-safe
  // calls are allowed (the DDS threads may hold the allocator's locks).
  std::vector<char*> argv;
  for (auto& a : p.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : p.env) envp.push_back(e.data());
  envp.push_back(nullptr);
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  for (int c : s.cpus) CPU_SET(c, &cpus);
  const std::string warn_cpu = "[naostack] warning: " + s.name + ": CPU affinity not applied\n";
  const std::string warn_rt = "[naostack] warning: " + s.name + ": SCHED_FIFO " + std::to_string(s.realtime_priority) +
                              " not permitted (needs CAP_SYS_NICE or an rtprio limit), running SCHED_OTHER\n";
  const std::string warn_nice =
      "[naostack] warning: " + s.name + ": nice " + std::to_string(s.nice) + " not permitted\n";
  const std::string exec_fail = "[naostack] " + s.name + ": cannot execute " + p.argv[0] + "\n";

  sigset_t child_mask;
  sigemptyset(&child_mask);
  if (s.hold_stop_signals) {
    sigaddset(&child_mask, SIGINT);
    sigaddset(&child_mask, SIGTERM);
  }

  int pipefd[2] = {-1, -1};
  if (options_.prefix_output && ::pipe2(pipefd, O_CLOEXEC) != 0) pipefd[0] = pipefd[1] = -1;
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    log_ << "naostack: fork for '" << s.name << "' failed: " << std::strerror(errno) << "\n";
    if (pipefd[0] >= 0) {
      ::close(pipefd[0]);
      ::close(pipefd[1]);
    }
    p.state = ProcState::backoff;
    p.restart_at_ns = now_ns + static_cast<uint64_t>(backoff_s(s.restart, 1) * 1e9);
    return;
  }
  if (pid == 0) {
    // Own process group: a Ctrl-C in the terminal reaches the launcher only, which then stops
    // the services in order. If the launcher dies, the services get SIGTERM.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);
    // The launcher blocks signals and exec keeps the mask: a program that collects SIGINT and
    // SIGTERM itself keeps them blocked, so one sent while it is still loading stays pending
    // until it asks (stack.hpp, hold_stop_signals); any other gets them unblocked.
    ::sigprocmask(SIG_SETMASK, &child_mask, nullptr);
    if (pipefd[1] >= 0) {
      ::dup2(pipefd[1], 1);
      ::dup2(pipefd[1], 2);
    }
    if (!s.cpus.empty() && ::sched_setaffinity(0, sizeof cpus, &cpus) != 0) say(2, warn_cpu.c_str());
    if (s.realtime_priority > 0) {
      sched_param sp{};
      sp.sched_priority = s.realtime_priority;
      if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) say(2, warn_rt.c_str());
    } else if (s.nice != 0 && ::setpriority(PRIO_PROCESS, 0, s.nice) != 0) {
      say(2, warn_nice.c_str());
    }
    ::execve(argv[0], argv.data(), envp.data());
    say(2, exec_fail.c_str());
    ::_exit(127);
  }
  if (pipefd[1] >= 0) ::close(pipefd[1]);
  if (p.out_fd >= 0) {
    drain(p, true);
    ::close(p.out_fd);
  }
  p.out_fd = pipefd[0];
  if (p.out_fd >= 0) ::fcntl(p.out_fd, F_SETFL, O_NONBLOCK);
  p.pid = pid;
  p.state = ProcState::starting;
  p.start_ns = now_ns;
  p.ready_ns = 0;
  p.ready_nodes.clear();
  if (p.ever_started) {
    log_ << "naostack: restarted '" << s.name << "' as pid " << pid << " (restart " << p.restarts << ")\n";
  } else {
    log_ << "naostack: started '" << s.name << "' pid " << pid << "\n";
  }
  p.ever_started = true;
  log_.flush();
}

void Supervisor::on_exit(Proc& p, int status, uint64_t now_ns)
{
  const auto& r = p.spec.restart;
  const double ran_s = (now_ns - p.start_ns) * 1e-9;
  p.last_exit = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? -WTERMSIG(status) : status;
  drain(p, true);
  log_ << "naostack: '" << p.spec.name << "' (pid " << p.pid << ") " << (WIFSIGNALED(status) ? "crashed: " : "")
       << describe_exit(status) << " after " << secs(ran_s);
  p.pid = 0;
  if (!r.enabled) {
    p.state = ProcState::failed;
    p.message = describe_exit(status) + ", restart disabled";
    log_ << ", restart disabled\n";
    return;
  }
  if (ran_s >= r.reset_after_s) p.consecutive = 0;
  while (!p.restart_times.empty() && (now_ns - p.restart_times.front()) * 1e-9 > r.window_s) {
    p.restart_times.pop_front();
  }
  if (static_cast<int>(p.restart_times.size()) >= r.max_restarts) {
    p.state = ProcState::failed;
    p.message = "restart limit reached (" + std::to_string(r.max_restarts) + " in " + secs(r.window_s) +
                "), last: " + describe_exit(status);
    log_ << "; restart limit " << r.max_restarts << " in " << secs(r.window_s) << " reached, not restarted\n";
    return;
  }
  ++p.consecutive;
  const double b = backoff_s(r, p.consecutive);
  p.state = ProcState::backoff;
  p.restart_at_ns = now_ns + static_cast<uint64_t>(b * 1e9);
  p.restart_times.push_back(now_ns);
  ++p.restarts;
  p.message = "last: " + describe_exit(status);
  log_ << "; restart " << p.restarts << " in " << secs(b) << "\n";
  log_.flush();
}

void Supervisor::drain(Proc& p, bool all)
{
  if (p.out_fd < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(p.out_fd, buf, sizeof buf);
    if (n <= 0) break;
    p.out_buf.append(buf, static_cast<size_t>(n));
    if (p.out_buf.size() > (1u << 20)) p.out_buf.erase(0, p.out_buf.size() - (1u << 20));
  }
  size_t pos;
  while ((pos = p.out_buf.find('\n')) != std::string::npos) {
    std::cerr << "[" << p.spec.name << "] " << p.out_buf.substr(0, pos) << "\n";
    p.out_buf.erase(0, pos + 1);
  }
  if (all && !p.out_buf.empty()) {
    std::cerr << "[" << p.spec.name << "] " << p.out_buf << "\n";
    p.out_buf.clear();
  }
}

void Supervisor::step(uint64_t now_ns, int timeout_ms, int wake_fd)
{
  // Output (and the wait).
  std::vector<pollfd> fds;
  for (auto& p : procs_) {
    if (p.out_fd >= 0) fds.push_back({p.out_fd, POLLIN, 0});
  }
  if (wake_fd >= 0) fds.push_back({wake_fd, POLLIN, 0});
  if (!fds.empty()) {
    ::poll(fds.data(), fds.size(), timeout_ms);
  } else if (timeout_ms > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
  }
  now_ns = std::max(now_ns, runtime::now_ns());
  for (auto& p : procs_) drain(p, false);
  if (stopping_) return;

  // Exits.
  for (auto& p : procs_) {
    if (p.pid <= 0) continue;
    int status = 0;
    const pid_t r = ::waitpid(p.pid, &status, WNOHANG);
    if (r == p.pid) on_exit(p, status, now_ns);
  }
  // Starts and restarts, in stack order; a wait_ready process holds back the ones after it.
  bool blocked = false;
  for (auto& p : procs_) {
    if (p.state == ProcState::missing || p.state == ProcState::failed) continue;
    if (!p.ever_started && p.state == ProcState::stopped && !blocked) spawn(p, now_ns);
    if (p.state == ProcState::backoff && now_ns >= p.restart_at_ns) spawn(p, now_ns);
    if (p.state == ProcState::starting && p.spec.ready == ReadyKind::started && p.pid > 0 &&
        now_ns - p.start_ns >= 200'000'000ull) {
      // "started": alive for 200 ms, so an executable that fails at once is not called ready.
      mark_ready(p, now_ns);
    }
    if (p.spec.wait_ready && p.state != ProcState::ready) blocked = true;
  }
  check_all_ready(now_ns);
}

void Supervisor::mark_ready(Proc& p, uint64_t now_ns)
{
  if (p.state != ProcState::starting) return;
  p.state = ProcState::ready;
  p.ready_ns = now_ns;
  const double dt = (now_ns - p.start_ns) * 1e-9;
  if (p.restarts == 0) {
    log_ << "naostack: '" << p.spec.name << "' ready in " << secs(dt) << "\n";
  } else {
    log_ << "naostack: '" << p.spec.name << "' ready again " << secs(dt) << " after restart " << p.restarts << "\n";
  }
  log_.flush();
}

void Supervisor::on_service_status(const std::string& service, uint32_t pid, uint64_t now_ns)
{
  for (auto& p : procs_) {
    if (p.pid <= 0 || static_cast<uint32_t>(p.pid) != pid || p.spec.ready != ReadyKind::status) continue;
    p.ready_nodes.insert(service);
    bool all = true;
    for (const auto& n : p.spec.services) all = all && p.ready_nodes.count(n);
    if (all) mark_ready(p, now_ns);
  }
}

void Supervisor::on_topic_sample(const std::string& topic, uint64_t now_ns)
{
  for (auto& p : procs_) {
    if (p.pid > 0 && p.spec.ready == ReadyKind::topic && p.spec.ready_topic == topic && now_ns > p.start_ns) {
      mark_ready(p, now_ns);
    }
  }
}

bool Supervisor::all_ready() const
{
  bool any = false;
  for (const auto& p : procs_) {
    if (p.state == ProcState::missing) continue;
    if (p.state != ProcState::ready) return false;
    any = true;
  }
  return any;
}

void Supervisor::check_all_ready(uint64_t now_ns)
{
  if (all_ready_s_ == 0 && all_ready()) {
    all_ready_s_ = std::max(1e-9, (now_ns - t0_ns_) * 1e-9);
    size_t n = 0, skipped = 0;
    for (const auto& p : procs_) (p.state == ProcState::missing ? skipped : n)++;
    log_ << "naostack: all ready in " << secs(all_ready_s_) << " (" << n << " processes";
    if (skipped) log_ << ", " << skipped << " optional skipped";
    log_ << ")\n";
    log_.flush();
  }
  if (all_ready_s_ == 0 && !timeout_reported_ && (now_ns - t0_ns_) * 1e-9 > stack_.ready_timeout_s) {
    timeout_reported_ = true;
    log_ << "naostack: not all ready after " << secs(stack_.ready_timeout_s) << ":";
    for (const auto& p : procs_) {
      if (p.state == ProcState::ready || p.state == ProcState::missing) continue;
      log_ << " " << p.spec.name << " (" << to_string(p.state);
      if (p.state == ProcState::starting && p.spec.ready == ReadyKind::status) {
        log_ << ", no nao/service_status yet from";
        for (const auto& n : p.spec.services)
          if (!p.ready_nodes.count(n)) log_ << " " << n;
      } else if (p.state == ProcState::starting && p.spec.ready == ReadyKind::topic) {
        log_ << ", nothing on " << p.spec.ready_topic << " yet";
      } else if (!p.message.empty()) {
        log_ << ", " << p.message;
      }
      log_ << ")";
    }
    log_ << "\n";
    log_.flush();
  }
}

int Supervisor::stop_all()
{
  stopping_ = true;
  int unclean = 0;
  for (auto it = procs_.rbegin(); it != procs_.rend(); ++it) {
    Proc& p = *it;
    if (p.pid <= 0) {
      if (p.state == ProcState::backoff) p.state = ProcState::stopped;
      continue;
    }
    const uint64_t t0 = runtime::now_ns();
    ::kill(p.pid, SIGTERM);
    int status = 0;
    bool gone = false;
    bool killed = false;
    for (;;) {
      const pid_t r = ::waitpid(p.pid, &status, WNOHANG);
      if (r == p.pid || (r < 0 && errno == ECHILD)) {
        gone = true;
        break;
      }
      drain(p, false);
      const double waited = (runtime::now_ns() - t0) * 1e-9;
      if (!killed && waited > p.spec.stop_timeout_s) {
        log_ << "naostack: '" << p.spec.name << "' did not stop within " << secs(p.spec.stop_timeout_s)
             << ", SIGKILL\n";
        ::kill(p.pid, SIGKILL);
        killed = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    drain(p, true);
    log_ << "naostack: stopped '" << p.spec.name << "' (pid " << p.pid << ", "
         << (gone ? describe_exit(status) : "gone") << ") in " << secs((runtime::now_ns() - t0) * 1e-9) << "\n";
    // Ended by the signal it was sent (a program without a handler), or exit 0: a clean stop.
    // Anything else is said, not hidden: an abort while stopping loses what the process had not
    // written yet and is a crash like any other.
    const bool by_stop_signal = WIFSIGNALED(status) && (WTERMSIG(status) == SIGTERM || WTERMSIG(status) == SIGINT);
    if (killed) {
      ++unclean;
    } else if (gone && WIFSIGNALED(status) && !by_stop_signal) {
      ++unclean;
      log_ << "naostack: '" << p.spec.name << "' crashed while stopping: " << describe_exit(status) << "\n";
    } else if (gone && WIFEXITED(status) && WEXITSTATUS(status) != 0) {
      ++unclean;
      log_ << "naostack: '" << p.spec.name << "' did not stop cleanly: " << describe_exit(status) << "\n";
    }
    log_.flush();
    p.last_exit = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? -WTERMSIG(status) : 0;
    p.pid = 0;
    p.state = ProcState::stopped;
  }
  return unclean;
}

std::vector<ProcessInfo> Supervisor::snapshot(uint64_t now_ns) const
{
  std::vector<ProcessInfo> out;
  for (const auto& p : procs_) {
    ProcessInfo i;
    i.name = p.spec.name;
    for (const auto& n : p.spec.nodes) i.nodes += (i.nodes.empty() ? "" : ",") + n;
    i.pid = p.pid;
    i.state = p.state;
    i.restarts = p.restarts;
    i.last_exit = p.last_exit;
    i.uptime_s = p.pid > 0 ? (now_ns - p.start_ns) * 1e-9 : 0;
    i.ready_s = p.ready_ns ? (p.ready_ns - p.start_ns) * 1e-9 : 0;
    i.message = p.message;
    out.push_back(i);
  }
  return out;
}

std::set<std::string> Supervisor::ready_topics() const
{
  std::set<std::string> t;
  for (const auto& p : procs_) {
    if (p.spec.ready == ReadyKind::topic && p.state != ProcState::missing) t.insert(p.spec.ready_topic);
  }
  return t;
}

pid_t Supervisor::pid_of(const std::string& name) const
{
  for (const auto& p : procs_) {
    if (p.spec.name == name) return p.pid;
  }
  return 0;
}

}  // namespace naostack::deploy
