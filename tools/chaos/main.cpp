// naostack-chaos: runs the whole sim stack (robot side and the laptop's monitor) for a while and
// injects faults on a seeded schedule while it runs (issue 20); prints one JSON report.
//
//   naostack-chaos [--seconds S | --minutes M] [--seed N] [--report FILE] [--check]
//                  [--domain N] [--kinds k1,k2] [--monitor-port P] [--work-dir DIR] [--no-netns]
//
// Faults: SIGKILL of a random service, LoLA drop / stall / malformed / truncated frames (the
// simulator's sim/fault), a camera stall, the log disk full and free again (a tmpfs of its own),
// a second robot joining and leaving, the link between the robot and the laptop dropped and
// restored. Where network namespaces can be made (root), the robot side runs in a "robot"
// namespace and the monitor in a "laptop" one, joined by a veth LAN, with the team-facing
// processes on the robot profile as on a NAO (config/stacks/robot.yaml). Exit 0 when the run
// ended, 1 with --check when a check failed, 2 on bad arguments or when the stack did not come up.
#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "nao.h"
#include "services/logger/log_reader.hpp"
#include "services/runtime/node.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"
#include "tools/chaos/chaos.hpp"
#include "tools/chaos/lan.hpp"

namespace fs = std::filesystem;
namespace rt = naostack::runtime;
using namespace naostack::chaos;

namespace {

std::atomic<bool> g_stop{false};

double now_s()
{
  return static_cast<double>(rt::now_ns()) * 1e-9;
}

void usage(std::ostream& o)
{
  o << "usage: naostack-chaos [options]\n"
       "  --seconds S | --minutes M  how long the faults go on (default 180 s)\n"
       "  --seed N               the fault schedule's seed (default 1)\n"
       "  --report FILE          write the JSON report here as well as to stdout\n"
       "  --check                exit 1 if any check of the report failed\n"
       "  --plan                 print the fault schedule (JSON) and exit, running nothing\n"
       "  --steady               no faults: the steady state, where any warning is a false alarm\n"
       "  --stack FILE           run this stack file (e.g. config/stacks/sim.yaml, the main job) instead\n"
       "                         of the sim stack with the run's own sockets and log disk; with --steady\n"
       "  --browser              the monitor's page open in headless Chromium for the whole run\n"
       "  --kinds a,b            only these faults (kill, lola_drop, lola_stall, lola_malformed,\n"
       "                         lola_truncated, camera_stall, disk_full, robot_join, link_drop)\n"
       "  --no-netns             robot and monitor on one host's loopback (no link_drop); by default they\n"
       "                         are two network namespaces when this can make them (root)\n"
       "  --kill-targets a,b     processes a kill may hit (default every one but the simulator)\n"
       "  --domain N             DDS domain (default $NAOSTACK_DOMAIN or 77)\n"
       "  --monitor-port P       the monitor's HTTP port (default 18088)\n"
       "  --work-dir DIR         stacks, overlays, logs and process output (default a new /tmp dir)\n"
       "  --bin-dir DIR          naostack binaries (default: next to this one)\n"
       "  --config-dir DIR       config folder (default $NAOSTACK_CONFIG_DIR)\n";
}

void write_file(const fs::path& p, const std::string& text)
{
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

// A child process with its output in a file of the work dir.
struct Child {
  pid_t pid = -1;
  int exit_code = 0;
  bool exited = false;
};

Child spawn(const std::vector<std::string>& argv, const fs::path& out,
            const std::map<std::string, std::string>& env = {})
{
  Child c;
  c.pid = ::fork();
  if (c.pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (c.pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::setpgid(0, 0);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    ::execv(a[0], a.data());
    std::fprintf(stderr, "naostack-chaos: cannot execute %s: %s\n", a[0], std::strerror(errno));
    ::_exit(127);
  }
  return c;
}

// SIGTERM, then up to timeout for it to exit; SIGKILL to its group after that (exit 137).
int stop_child(Child& c, double timeout_s)
{
  if (c.pid <= 0 || c.exited) return c.exit_code;
  ::kill(c.pid, SIGTERM);
  const double until = now_s() + timeout_s;
  int st = 0;
  while (now_s() < until) {
    const pid_t r = ::waitpid(c.pid, &st, WNOHANG);
    if (r == c.pid) {
      c.exited = true;
      c.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return c.exit_code;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-c.pid, SIGKILL);
  ::waitpid(c.pid, &st, 0);
  c.exited = true;
  c.exit_code = 137;
  return c.exit_code;
}

double rss_mb(uint32_t pid)
{
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

int open_fds(uint32_t pid)
{
  DIR* d = ::opendir(("/proc/" + std::to_string(pid) + "/fd").c_str());
  if (!d) return -1;
  int n = 0;
  while (dirent* e = ::readdir(d))
    if (e->d_name[0] != '.') ++n;
  ::closedir(d);
  return n;
}

// GET /api/state of the monitor (HTTP/1.0, loopback): the body, or "" when it does not answer.
std::string http_get(int port, const std::string& path)
{
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return "";
  timeval tv{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    const std::string req = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, req.data(), req.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(req.size())) {
      char buf[8192];
      ssize_t n;
      while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<size_t>(n));
    }
  }
  ::close(fd);
  const auto body = out.find("\r\n\r\n");
  return body == std::string::npos ? "" : out.substr(body + 4);
}

// The log disk: a tmpfs of its own, so it can be filled (made as small as what it holds) and
// freed again without touching the machine's disks.
class LogDisk {
public:
  explicit LogDisk(const fs::path& dir) : dir_(dir)
  {
    fs::create_directories(dir);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=4g") == 0;
    if (!mounted_) why_ = std::string("cannot mount a tmpfs for the logs (needs root): ") + std::strerror(errno);
  }
  ~LogDisk()
  {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  const std::string& unavailable() const { return why_; }
  // Full: the tmpfs shrunk to what it holds plus a little, the rest taken by a ballast file.
  bool fill(std::string& error)
  {
    struct statvfs s {};
    if (::statvfs(dir_.c_str(), &s) != 0) return error = std::strerror(errno), false;
    const uint64_t used = static_cast<uint64_t>(s.f_blocks - s.f_bfree) * s.f_frsize;
    const std::string opt = "size=" + std::to_string(used + (4u << 20));
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, opt.c_str()) != 0)
      return error = std::string("remount ") + opt + ": " + std::strerror(errno), false;
    const int fd = ::open((dir_ / "ballast").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return error = std::string("ballast: ") + std::strerror(errno), false;
    std::vector<char> chunk(64 * 1024, 'x');
    while (::write(fd, chunk.data(), chunk.size()) > 0) {
    }
    ::close(fd);
    return true;
  }
  void free_again()
  {
    fs::remove(dir_ / "ballast");
    ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, "size=4g");
  }

private:
  fs::path dir_;
  bool mounted_ = false;
  std::string why_;
};

std::string monitor_entry(int port, const std::vector<std::string>& more)
{
  std::string args = "\"--port\", \"" + std::to_string(port) + "\"";
  for (const auto& m : more) args += ", \"" + m + "\"";
  return "{name: monitor, exec: naostack-monitor, args: [" + args + "], ready: started, hold_stop_signals: true}";
}

// How a run lays out its hosts.
struct Layout {
  bool monitor = true;       // the monitor is a process of this stack (one host)
  bool team_facing = false;  // what the laptop shows on the robot profile, as on a NAO
};

std::string restart_yaml()
{
  return "restart: {initial_backoff_s: 0.1, backoff_factor: 2.0, max_backoff_s: 5.0, max_restarts: 10, window_s: 60.0, "
         "reset_after_s: 30.0}\n";
}

std::string stack_yaml(const std::string& name, const fs::path& overlay, int monitor_port, bool full, Layout layout)
{
  // The processes of config/stacks/sim.yaml (the main job), each with the run's overlay folder
  // (its own LoLA socket, log folder, identity); a joining robot runs the robot's spine only.
  // On two hosts the processes whose output the laptop shows are on the robot profile, as in
  // config/stacks/robot.yaml; the rest stay robot-local.
  std::ostringstream y;
  const std::string ov = overlay.string();
  const std::string team = layout.team_facing ? "profile: robot, " : "";
  y << "stack: " << name << "\nprofile: loopback\nready_timeout_s: 20.0\n"
    << restart_yaml() << "processes:\n"
    << "  - {name: sim, exec: naostack-sim, args: [\"--overlay\", \"" << ov << "\"], services: [sim], "
    << "hold_stop_signals: true}\n"
    << "  - {name: hal_nao, nodes: [hal_nao], overlays: [\"" << ov << "\"]}\n";
  if (full) {
    y << "  - {name: field_color, nodes: [field_color], overlays: [\"" << ov << "\"]}\n"
      << "  - {name: perception, nodes: [field_boundary, visual_obstacles], " << team << "overlays: [\"" << ov
      << "\"]}\n"
      << "  - {name: obstacles, nodes: [us_obstacles, obstacle_model], overlays: [\"" << ov << "\"]}\n"
      << "  - {name: logger, nodes: [logger], nice: 10, stop_timeout_s: 10.0, " << team << "overlays: [\"" << ov
      << "\"]}\n";
  }
  y << "  - {name: health, nodes: [health], " << team << "overlays: [\"" << ov << "\"]}\n"
    << "  - {name: gamecontroller, nodes: [identity, gamecontroller, team_comm], " << team
    << "overlays: [\"stacks/sim-identity\", \"" << ov << "\"]}\n";
  if (full && layout.monitor) y << "  - " << monitor_entry(monitor_port, {}) << "\n";
  return y.str();
}

// The laptop's stack on a host of its own: the monitor, on the robot profile, finding the robot
// at its address.
std::string laptop_stack_yaml(int monitor_port, const std::string& robot_ip)
{
  return "stack: chaos-laptop\nprofile: loopback\nready_timeout_s: 20.0\n" + restart_yaml() + "processes:\n  - " +
         monitor_entry(monitor_port, {"--profile", "robot", "--peer", robot_ip}) + "\n";
}

struct Args {
  double seconds = 180;
  uint32_t seed = 1;
  std::string report;
  bool check = false;
  bool plan = false;
  bool steady = false;
  bool browser = false;
  bool netns = true;
  fs::path stack;
  std::vector<std::string> kinds;
  std::vector<std::string> kill_targets;
  int domain = -1;
  int monitor_port = 18088;
  fs::path work, bin, config;
};

}  // namespace

int main(int argc, char** argv)
{
  // Signals: a SIGINT/SIGTERM ends the run early, with its report.
  ::signal(SIGINT, [](int) { g_stop = true; });
  ::signal(SIGTERM, [](int) { g_stop = true; });
  ::signal(SIGPIPE, SIG_IGN);
  Args a;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string k = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(k + " needs a value");
        return argv[++i];
      };
      auto number = [&](double lo, double hi) {
        const std::string v = value();
        size_t used = 0;
        double d = 0;
        try {
          d = std::stod(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != v.size() || !(d >= lo && d <= hi))
          throw std::invalid_argument(k + " '" + v + "': expected a number in [" + std::to_string(lo) + ", " +
                                      std::to_string(hi) + "]");
        return d;
      };
      if (k == "--seconds")
        a.seconds = number(30, 86400);
      else if (k == "--minutes")
        a.seconds = number(0.5, 1440) * 60;
      else if (k == "--seed")
        a.seed = static_cast<uint32_t>(number(0, 4294967295.0));
      else if (k == "--report")
        a.report = value();
      else if (k == "--check")
        a.check = true;
      else if (k == "--plan")
        a.plan = true;
      else if (k == "--steady")
        a.steady = true;
      else if (k == "--browser")
        a.browser = true;
      else if (k == "--no-netns")
        a.netns = false;
      else if (k == "--stack")
        a.stack = value();
      else if (k == "--domain")
        a.domain = static_cast<int>(number(0, 232));
      else if (k == "--monitor-port")
        a.monitor_port = static_cast<int>(number(1024, 65535));
      else if (k == "--work-dir")
        a.work = value();
      else if (k == "--bin-dir")
        a.bin = value();
      else if (k == "--config-dir")
        a.config = value();
      else if (k == "--kinds") {
        std::stringstream ss(value());
        const auto known = all_kinds();
        for (std::string s; std::getline(ss, s, ',');) {
          if (std::find(known.begin(), known.end(), s) == known.end())
            throw std::invalid_argument("--kinds: unknown fault '" + s + "'");
          a.kinds.push_back(s);
        }
      } else if (k == "--kill-targets") {
        std::stringstream ss(value());
        for (std::string s; std::getline(ss, s, ',');) a.kill_targets.push_back(s);
      } else if (k == "-h" || k == "--help") {
        usage(std::cout);
        return 0;
      } else {
        throw std::invalid_argument("unknown option " + k);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-chaos: " << e.what() << "\n";
    usage(std::cerr);
    return 2;
  }
  if (a.domain < 0) {
    const char* d = std::getenv("NAOSTACK_DOMAIN");
    a.domain = d ? std::atoi(d) : 77;
  }
  if (a.bin.empty()) a.bin = rt::executable_dir();
  if (a.bin.empty()) a.bin = ".";
  if (a.config.empty()) a.config = rt::config_dir();
  a.config = fs::absolute(a.config);
  if (a.work.empty()) {
    char tmpl[] = "/tmp/naostack-chaos-XXXXXX";
    if (!::mkdtemp(tmpl)) {
      std::cerr << "naostack-chaos: cannot make a work dir: " << std::strerror(errno) << "\n";
      return 2;
    }
    a.work = tmpl;
  }
  fs::create_directories(a.work);
  const std::string r1 = "chaos1", r2 = "chaos2";

  Observations obs;
  obs.robot = r1;
  LogDisk disk(a.work / "logs");
  ScheduleOptions so;
  so.seed = a.seed;
  so.duration_s = a.seconds;
  so.kinds = a.kinds;
  so.join_robot = r2;
  so.kill_targets = {"hal_nao", "field_color", "perception",     "obstacles",
                     "logger",  "health",      "gamecontroller", "monitor"};
  for (const auto& k : a.kill_targets) {
    if (std::find(so.kill_targets.begin(), so.kill_targets.end(), k) == so.kill_targets.end()) {
      std::cerr << "naostack-chaos: --kill-targets: '" << k << "' is not a process of the stack\n";
      return 2;
    }
  }
  if (!a.kill_targets.empty()) so.kill_targets = a.kill_targets;
  auto without_kind = [&](const std::string& kind, const std::string& why) {
    obs.notes.push_back(kind + " not run: " + why);
    if (so.kinds.empty()) so.kinds = all_kinds();
    so.kinds.erase(std::remove(so.kinds.begin(), so.kinds.end(), kind), so.kinds.end());
  };
  if (!disk.unavailable().empty()) without_kind("disk_full", disk.unavailable());
  // Two hosts, the robot and the laptop, where namespaces can be made: this thread (and every
  // process and DDS participant it starts) is on the robot's.
  std::unique_ptr<naostack::netns::Lan> lan;
  const naostack::netns::Lan::Host* robot_host = nullptr;
  const naostack::netns::Lan::Host* laptop_host = nullptr;
  if (!a.netns) {
    without_kind("link_drop", "--no-netns: the robot and the monitor on one host");
  } else if (!a.stack.empty()) {
    without_kind("link_drop", "--stack runs its stack file as it is, on one host");
  } else if (!a.plan) {
    lan = std::make_unique<naostack::netns::Lan>();
    std::string why = lan->unavailable();
    if (why.empty()) {
      robot_host = &lan->add_host("r");
      laptop_host = &lan->add_host("l");
      if (robot_host->ns.empty() || laptop_host->ns.empty()) why = lan->error();
    }
    if (why.empty()) naostack::netns::Lan::enter(*robot_host, why);
    if (!why.empty()) {
      lan.reset();
      robot_host = laptop_host = nullptr;
      without_kind("link_drop", "no network namespaces here (" + why + "): the robot and the monitor on one host");
    } else {
      obs.notes.push_back("two hosts: the robot side in network namespace " + robot_host->ns + " (" + robot_host->ip +
                          "), the monitor in " + laptop_host->ns + " (" + laptop_host->ip + "), on a veth LAN");
      obs.standing_warnings["insecure"] =
          "the team-facing processes reach the laptop without DDS Security (a lab, not a game): health says so "
          "for the whole run";
    }
  }
  obs.faults = make_schedule(so);
  if (!a.stack.empty() && !a.steady) {
    std::cerr << "naostack-chaos: --stack needs --steady (faults need the run's own LoLA sockets and log disk)\n";
    return 2;
  }
  if (a.steady) obs.faults.clear();
  if (a.plan) {
    obs.duration_s = a.seconds;
    std::cout << report_json(obs, {}, a.seed) << "\n";
    return 0;
  }

  // Overlays: each robot its own LoLA socket; the first robot's logs on the log disk; the
  // joining robot renders no camera (it is there for the monitor and the team, not perception)
  // and is player 2.
  const fs::path ov1 = a.work / "overlay-1", ov2 = a.work / "overlay-2";
  fs::create_directories(ov1);
  fs::create_directories(ov2);
  const std::string sock1 = (a.work / "lola-1").string(), sock2 = (a.work / "lola-2").string();
  write_file(ov1 / "sim.yaml", "lola:\n  socket: " + sock1 + "\n");
  write_file(ov1 / "hal_nao.yaml", "socket_path: " + sock1 + "\n");
  write_file(ov1 / "logger.yaml", "directory: " + (a.work / "logs").string() + "\n");
  write_file(ov2 / "sim.yaml", "lola:\n  socket: " + sock2 + "\ncamera:\n  upper: false\n  lower: false\n");
  write_file(ov2 / "hal_nao.yaml", "socket_path: " + sock2 + "\n");
  write_file(ov2 / "identity.yaml", "player_number: 2\ngoalkeeper: false\n");
  const Layout layout{!lan, lan != nullptr};
  write_file(a.work / "stack-1.yaml", stack_yaml("chaos", ov1, a.monitor_port, true, layout));
  write_file(a.work / "stack-2.yaml", stack_yaml("chaos-join", ov2, a.monitor_port, false, layout));
  if (lan) write_file(a.work / "stack-laptop.yaml", laptop_stack_yaml(a.monitor_port, robot_host->ip));
  // The robots' team-facing participants find the laptop at its address (as `naostack deploy`
  // configures a NAO); the robot-local ones never leave the robot's host.
  std::map<std::string, std::string> robot_env;
  if (lan) robot_env["NAOSTACK_PEERS"] = laptop_host->ip;
  auto on_laptop = [&](const std::vector<std::string>& argv) { return lan ? lan->in(*laptop_host, argv) : argv; };
  // Runs `fn` on a thread of its own in the laptop's namespace (sockets it opens are there).
  auto at_laptop = [&](const std::function<void()>& fn) {
    if (!lan) return fn();
    std::thread([&] {
      std::string err;
      if (naostack::netns::Lan::enter(*laptop_host, err)) fn();
    }).join();
  };
  auto launcher_argv = [&](const std::string& robot, const std::string& stack) {
    return std::vector<std::string>{(a.bin / "naostack").string(),
                                    "run",
                                    (a.work / stack).string(),
                                    "--robot",
                                    robot,
                                    "--domain",
                                    std::to_string(a.domain),
                                    "--config-dir",
                                    a.config.string(),
                                    "--bin-dir",
                                    a.bin.string()};
  };

  // What the run watches, as the laptop and any consumer would.
  rt::ParticipantOptions po;
  po.robot = r1;
  po.domain = a.domain;
  po.profile = "loopback";
  po.name = "naostack-chaos";
  po.config_dir = a.config;
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (a.config / "qos" / "naostack.xml").c_str(), 0);
  rt::Participant part(po);
  std::mutex mu, node_mu;
  // The launchers' statuses and when each came: the robot's and (on two hosts) the laptop's, the
  // only ones on_launcher keeps (the joining robot's is not the run's to restart-check).
  struct LauncherSeen {
    nao::LauncherStatus status;
    double t = 0;
  };
  std::map<std::string, LauncherSeen> launchers;
  double t0 = 0;  // all ready: the schedule's zero
  bool tracking = false;
  std::map<std::string, size_t> open_span;  // warning -> index in obs.warnings
  std::set<std::string> raised_now;         // the robot's warnings in its newest team/health
  struct HalRun {
    uint64_t frames = 0, missed = 0, decode = 0, reconnects = 0, lost = 0;
  } hal_last;
  std::map<std::string, std::pair<uint64_t, uint64_t>> logger_files;  // file -> written, dropped
  std::string logger_file_now;
  std::map<int, std::pair<uint64_t, uint64_t>> camera_drops;  // camera -> dropped, not_rendered
  rt::TopicCounter c1, c2, c3, c4, c5;
  uint64_t health_camera_dropped = 0;
  const std::string laptop = "laptop";  // the laptop launcher's robot name (two hosts)
  auto on_launcher = [&](const nao::LauncherStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
    const std::string robot = s.robot().to_string();
    if (robot != r1 && robot != laptop) return;
    std::lock_guard l(mu);
    launchers[robot] = {s, now_s()};
  };
  rt::Subscription<nao::LauncherStatus> s_launcher(part, naostack::topics::launcher_status, "", c1, node_mu,
                                                   on_launcher, "");
  // On two hosts the monitor's launcher is the laptop's: a participant of the laptop's host reads it.
  std::unique_ptr<rt::Participant> part_laptop;
  std::unique_ptr<rt::Subscription<nao::LauncherStatus>> s_launcher_laptop;
  rt::TopicCounter c7;
  if (lan) {
    std::string err;
    at_laptop([&] {
      try {
        auto pl = po;
        pl.robot = laptop;
        pl.name = "naostack-chaos-laptop";
        part_laptop = std::make_unique<rt::Participant>(pl);
      } catch (const std::exception& e) {
        err = e.what();
      }
    });
    if (!part_laptop) {
      std::cerr << "naostack-chaos: no DDS participant on the laptop's host: " << err << "\n";
      return 2;
    }
    s_launcher_laptop =
        std::make_unique<rt::Subscription<nao::LauncherStatus>>(*part_laptop, naostack::topics::launcher_status, "", c7,
                                                                node_mu, on_launcher, "");
  }
  rt::Subscription<nao::RobotHealth> s_health(
      part, naostack::topics::health, "", c2, node_mu,
      [&](const nao::RobotHealth& h, const eprosima::fastdds::dds::SampleInfo&) {
        if (h.robot_name().to_string() != r1) return;
        std::lock_guard l(mu);
        std::set<std::string> now;
        for (const auto& w : h.warning_names()) now.insert(w.to_string());
        health_camera_dropped = std::max<uint64_t>(health_camera_dropped, h.camera_dropped());
        raised_now = now;
        if (!tracking) return;
        const double t = now_s() - t0;
        std::string rates;
        for (const auto& ts : h.topics()) {
          const std::string name = ts.topic().to_string();
          if (ts.output() &&
              (name.find(":nao/sensors") != std::string::npos || name.find(":nao/camera/") != std::string::npos))
            rates += (rates.empty() ? "" : ", ") + name + " " + std::to_string(ts.rate_hz()) + " Hz";
        }
        for (const auto& w : now) {
          if (!open_span.count(w)) {
            open_span[w] = obs.warnings.size();
            obs.warnings.push_back({w, t, -1, rates});
          }
        }
        for (auto it = open_span.begin(); it != open_span.end();) {
          if (!now.count(it->first)) {
            obs.warnings[it->second].cleared_s = t;
            it = open_span.erase(it);
          } else {
            ++it;
          }
        }
      },
      "*");
  rt::Subscription<nao::HalStatus> s_hal(
      part, naostack::topics::hal_status, "", c3, node_mu,
      [&](const nao::HalStatus& h, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        // Counters of one hal_nao run: smaller than before means a new run, counted from 0.
        auto delta = [](uint64_t now, uint64_t& last) {
          const uint64_t d = now >= last ? now - last : now;
          last = now;
          return d;
        };
        obs.lola_frames += delta(h.frames(), hal_last.frames);
        const uint64_t missed = delta(h.missed_replies(), hal_last.missed);
        obs.decode_errors += delta(h.decode_errors(), hal_last.decode);
        obs.reconnects += delta(h.reconnects(), hal_last.reconnects);
        obs.missed_total += missed;
        if (missed && tracking) obs.missed_replies.push_back({now_s() - t0, missed});
        obs.drops["nao/sensors (LoLA frames lost, hal_nao)"] += delta(h.lost_frames(), hal_last.lost);
      },
      "");
  rt::Subscription<nao::LoggerStatus> s_logger(
      part, naostack::topics::logger_status, "", c4, node_mu,
      [&](const nao::LoggerStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        const std::string f = s.file().to_string();
        if (f.empty()) return;
        auto& e = logger_files[f];
        e.first = std::max<uint64_t>(e.first, s.records_written());
        e.second = std::max<uint64_t>(e.second, s.dropped_records());
        logger_file_now = f;
      },
      "");
  rt::Subscription<nao::CameraStatus> s_camera(
      part, naostack::topics::camera_status, "", c5, node_mu,
      [&](const nao::CameraStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        for (const auto& c : s.cameras()) camera_drops[c.camera()] = {c.dropped(), c.not_rendered()};
      },
      "");
  rt::TopicCounter c6;
  rt::Publication<nao::SimFault> pub_fault(part, naostack::topics::sim_fault, "", c6);

  std::vector<std::string> argv1 = launcher_argv(r1, "stack-1.yaml");
  if (!a.stack.empty()) argv1[2] = fs::absolute(a.stack).string();
  Child l1 = spawn(argv1, a.work / "launcher-1.log", robot_env);
  Child l_laptop;
  if (lan) l_laptop = spawn(on_laptop(launcher_argv(laptop, "stack-laptop.yaml")), a.work / "launcher-laptop.log");
  std::cerr << "naostack-chaos: stack started (pid " << l1.pid << "), work dir " << a.work.string() << "\n";
  // Up: all ready, as the launchers say.
  const double up_deadline = now_s() + 90;
  auto all_ready = [&](const std::string& robot) {
    const auto it = launchers.find(robot);
    return it != launchers.end() && it->second.status.all_ready();
  };
  for (;;) {
    {
      std::lock_guard l(mu);
      if (all_ready(r1) && (!lan || all_ready(laptop))) break;
    }
    const bool gone = ::waitpid(l1.pid, nullptr, WNOHANG) == l1.pid ||
                      (l_laptop.pid > 0 && ::waitpid(l_laptop.pid, nullptr, WNOHANG) == l_laptop.pid);
    if (now_s() > up_deadline || g_stop || gone) {
      std::cerr << "naostack-chaos: the stack did not come up (see the launcher logs in " << a.work.string() << ")\n";
      stop_child(l1, 20);
      stop_child(l_laptop, 20);
      return 2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // Settling: at least ten seconds (the colour model learns the field, rates reach their
  // figures), then until the robot's health has no warning but the layout's standing ones: a
  // warning of the start-up (LoLA frames lost while every process starts at once on two cores
  // stay in lost_frames' 10 s window) is not one of the run. From then on every warning counts.
  const double settle_from = now_s();
  std::this_thread::sleep_for(std::chrono::seconds(10));
  std::string at_start;
  for (;;) {
    std::set<std::string> left;
    {
      std::lock_guard l(mu);
      for (const auto& w : raised_now)
        if (!obs.standing_warnings.count(w)) left.insert(w);
    }
    if (left.empty() || now_s() - settle_from > 60 || g_stop) {
      for (const auto& w : left) at_start += (at_start.empty() ? "" : ", ") + w;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  {
    std::lock_guard l(mu);
    t0 = now_s();
    tracking = true;
  }
  obs.notes.push_back("settled " + std::to_string(static_cast<int>(std::lround(t0 - settle_from))) +
                      " s after all ready" +
                      (at_start.empty() ? std::string(" with no warning")
                                        : ", still warning " + at_start + " after 60 s (counted from here on)"));
  Child chromium;
  if (a.browser) {
    fs::create_directories(a.work / "chromium");
    chromium = spawn(on_laptop({"/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                                "--no-first-run", "--disable-background-networking", "--disable-component-update",
                                "--disable-sync", "--user-data-dir=" + (a.work / "chromium").string(),
                                "http://127.0.0.1:" + std::to_string(a.monitor_port) + "/"}),
                     a.work / "chromium.log");
  }
  std::cerr << "naostack-chaos: all ready; " << obs.faults.size() << " faults over " << a.seconds << " s (seed "
            << a.seed << ")\n";

  std::map<uint32_t, size_t> series_of;  // pid -> obs.processes index
  Child l2;
  size_t next_fault = 0;
  struct Pending {
    uint32_t old_pid;
    size_t kill_index;
  };
  std::vector<Pending> pending_kills;
  std::vector<std::pair<double, std::function<void()>>> undo;  // (t, action): ends of faults
  double next_sample = 0;
  auto process_pid = [&](const std::string& name) -> uint32_t {
    std::lock_guard l(mu);
    for (const auto& [robot, seen] : launchers)
      for (const auto& p : seen.status.processes())
        if (p.name().to_string() == name && p.state() == nao::PROCESS_READY) return p.pid();
    return 0;
  };
  auto send_fault = [&](const std::string& kind, double arg, uint8_t camera) {
    nao::SimFault f;
    f.header().stamp_ns(rt::now_ns());
    f.kind(kind);
    f.arg(arg);
    f.camera(camera);
    pub_fault.publish(f);
  };

  while (!g_stop) {
    const double t = now_s() - t0;
    if (t >= a.seconds) break;
    if (::waitpid(l1.pid, nullptr, WNOHANG) == l1.pid) {
      l1.exited = true;
      l1.exit_code = -1;
      obs.notes.push_back("the launcher exited during the run");
      break;
    }
    // Faults due.
    while (next_fault < obs.faults.size() && obs.faults[next_fault].at_s <= t) {
      Fault& f = obs.faults[next_fault];
      std::cerr << "naostack-chaos: " << t << " s: " << f.kind << (f.target.empty() ? "" : " " + f.target)
                << (f.arg ? " " + std::to_string(f.arg) : "") << "\n";
      if (f.kind == "kill") {
        const uint32_t pid = process_pid(f.target);
        if (pid && ::kill(static_cast<pid_t>(pid), SIGKILL) == 0) {
          std::lock_guard l(mu);
          if (f.target == "logger" && !logger_file_now.empty()) {
            obs.log_files.push_back({logger_file_now, 0, 0, 0, true, "", ""});
          }
          obs.kills.push_back({t, f.target, -1});
          pending_kills.push_back({pid, obs.kills.size() - 1});
        } else {
          obs.notes.push_back("kill of " + f.target + " at " + std::to_string(t) + " s skipped: not ready then");
        }
      } else if (f.kind == "camera_stall") {
        send_fault(f.kind, f.arg, f.target == "upper" ? 0 : f.target == "lower" ? 1 : 255);
      } else if (f.kind.rfind("lola_", 0) == 0) {
        send_fault(f.kind, f.arg, 0);
      } else if (f.kind == "disk_full") {
        std::string err;
        if (!disk.fill(err)) obs.notes.push_back("disk_full at " + std::to_string(t) + " s failed: " + err);
        undo.push_back({f.end_s, [&disk] { disk.free_again(); }});
      } else if (f.kind == "link_drop") {
        if (!lan->set_link(*robot_host, false))
          obs.notes.push_back("link_drop at " + std::to_string(t) + " s failed: the link did not go down");
        undo.push_back({f.end_s, [&] {
                          if (!lan->set_link(*robot_host, true)) obs.notes.push_back("the link did not come up again");
                        }});
      } else if (f.kind == "robot_join") {
        l2 = spawn(launcher_argv(r2, "stack-2.yaml"), a.work / "launcher-2.log", robot_env);
        undo.push_back({f.end_s, [&] {
                          const int rc = stop_child(l2, 20);
                          if (rc != 0) {
                            obs.notes.push_back(r2 + "'s launcher exited " + std::to_string(rc));
                            if (obs.launcher_exit == 0) obs.launcher_exit = rc;
                          }
                        }});
      }
      ++next_fault;
    }
    for (auto it = undo.begin(); it != undo.end();) {
      if (it->first <= t) {
        it->second();
        it = undo.erase(it);
      } else {
        ++it;
      }
    }
    // Killed processes: ready again = the new run's start + its start-to-ready.
    {
      std::lock_guard l(mu);
      for (auto it = pending_kills.begin(); it != pending_kills.end();) {
        bool done = false;
        for (const auto& [robot, seen] : launchers) {
          for (const auto& p : seen.status.processes()) {
            if (p.name().to_string() != obs.kills[it->kill_index].process || p.pid() == it->old_pid) continue;
            if (p.state() == nao::PROCESS_READY && p.ready_s() > 0) {
              const double ready_at = (seen.t - t0) - p.uptime_s() + p.ready_s();
              obs.kills[it->kill_index].ready_again_s = ready_at - obs.kills[it->kill_index].at_s;
              done = true;
            }
          }
        }
        if (done || t - obs.kills[it->kill_index].at_s > 30)
          it = pending_kills.erase(it);
        else
          ++it;
      }
    }
    // Once a second: memory and open files of every process, the monitor's view of each robot.
    if (t >= next_sample) {
      next_sample = t + 1.0;
      std::vector<std::pair<std::string, uint32_t>> procs = {{"launcher", static_cast<uint32_t>(l1.pid)}};
      if (l_laptop.pid > 0) procs.push_back({"launcher-laptop", static_cast<uint32_t>(l_laptop.pid)});
      {
        std::lock_guard l(mu);
        for (const auto& [robot, seen] : launchers)
          for (const auto& p : seen.status.processes())
            if (p.pid()) procs.push_back({p.name().to_string(), p.pid()});
      }
      for (const auto& [name, pid] : procs) {
        const double mb = rss_mb(pid);
        const int fds = open_fds(pid);
        if (mb < 0) continue;
        auto it = series_of.find(pid);
        if (it == series_of.end()) {
          it = series_of.emplace(pid, obs.processes.size()).first;
          obs.processes.push_back({name, pid, t, {}, {}});
        }
        obs.processes[it->second].rss_mb.push_back({t, mb});
        if (fds >= 0) obs.processes[it->second].open_fds.push_back({t, static_cast<uint32_t>(fds)});
      }
      std::string state;
      at_laptop([&] { state = http_get(a.monitor_port, "/api/state"); });
      static const std::regex robot_re(R"re(\{"name":"([^"]*)","online":(true|false),"age_s":([-0-9.eE+]+|null))re");
      for (auto m = std::sregex_iterator(state.begin(), state.end(), robot_re); m != std::sregex_iterator(); ++m) {
        const std::string robot = (*m)[1];
        obs.monitor_online[robot].push_back({t, (*m)[2] == "true"});
        if ((*m)[3] != "null") obs.monitor_age_s[robot].push_back({t, std::stod((*m)[3])});
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& u : undo) u.second();
  undo.clear();
  if (chromium.pid > 0) {
    if (::waitpid(chromium.pid, nullptr, WNOHANG) == chromium.pid)
      obs.notes.push_back("chromium exited during the run (see chromium.log)");
    else
      obs.notes.push_back("the monitor's page was open in headless chromium for the whole run");
    stop_child(chromium, 5);
  }
  {
    std::lock_guard l(mu);
    obs.duration_s = now_s() - t0;
    tracking = false;
  }
  if (l2.pid > 0 && !l2.exited) stop_child(l2, 20);
  const int rc1 = stop_child(l1, 40);
  if (rc1 != 0) {
    obs.notes.push_back("the launcher exited " + std::to_string(rc1) + " (see launcher-1.log)");
    obs.launcher_exit = rc1;
  }
  if (l_laptop.pid > 0) {
    const int rc = stop_child(l_laptop, 20);
    if (rc != 0) {
      obs.notes.push_back("the laptop's launcher exited " + std::to_string(rc) + " (see launcher-laptop.log)");
      if (obs.launcher_exit == 0) obs.launcher_exit = rc;
    }
  }

  // The log files as a reader sees them.
  {
    std::lock_guard l(mu);
    for (const auto& [f, wd] : logger_files) {
      obs.records_written += wd.first;
      obs.records_dropped += wd.second;
    }
    obs.drops["camera frames lost by the drivers (team/health camera_dropped)"] = health_camera_dropped;
    for (const auto& [cam, d] : camera_drops) {
      obs.drops[std::string(cam == 0 ? "nao/camera/upper" : "nao/camera/lower") + " (driver drops)"] = d.first;
      obs.drops[std::string(cam == 0 ? "nao/camera/upper" : "nao/camera/lower") + " (not rendered, the sim's load)"] =
          d.second;
    }
  }
  std::set<std::string> killed;
  for (const auto& f : obs.log_files) killed.insert(f.file);
  obs.log_files.clear();
  // Every file the logger named in its status, and every log in the run's log disk.
  std::set<std::string> files;
  for (const auto& [f, wd] : logger_files) files.insert(f);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(a.work / "logs", ec))
    if (e.path().extension() == ".nlog") files.insert(e.path().string());
  int renamed = 0;
  for (const auto& file : files) {
    // The logger renames its file when the robot's number arrives (<robot>_p<N>_...): a name
    // from its status that is gone was renamed, and the file is listed under its new name.
    if (!fs::exists(file) && logger_files.count(file)) {
      ++renamed;
      continue;
    }
    Observations::LogFile lf;
    lf.file = file;
    lf.killed_run = killed.count(lf.file) > 0;
    try {
      naostack::logger::LogReader r(lf.file);
      const size_t ntopics = r.header().topics.size();
      std::vector<naostack::logger::TopicCounts> counts;
      r.for_each([&](const naostack::logger::Record& rec) {
        if (rec.header.topic < ntopics) lf.records++;
        uint64_t stamp = 0;
        if (rec.header.topic == naostack::logger::kStatsTopic)
          naostack::logger::decode_stats(rec.cdr, rec.header.length, stamp, counts);
      });
      // What the logger's own counters (its last stats record) say it dropped, per topic.
      for (size_t i = 0; i < counts.size() && i < ntopics; ++i)
        if (counts[i].dropped)
          lf.dropped +=
              (lf.dropped.empty() ? "" : ", ") + r.header().topics[i].name + " " + std::to_string(counts[i].dropped);
      lf.truncated_bytes = r.truncated_bytes();
      lf.skipped_blocks = r.skipped_blocks();
    } catch (const std::exception& ex) {
      lf.error = ex.what();
    }
    obs.records_in_files += lf.records;
    obs.log_files.push_back(lf);
  }
  if (renamed)
    obs.notes.push_back(std::to_string(renamed) + " log files were renamed by the logger (the player number came)");

  const auto checks = evaluate(obs);
  const std::string json = report_json(obs, checks, a.seed);
  std::cout << json << "\n";
  if (!a.report.empty()) write_file(a.report, json + "\n");
  bool ok = true;
  for (const auto& c : checks) {
    std::cerr << "naostack-chaos: " << (c.ok ? "ok   " : "FAIL ") << c.name << ": " << c.detail << "\n";
    ok = ok && c.ok;
  }
  return a.check && !ok ? 1 : 0;
}
