// naostack: the team's one command.
//   naostack run STACK.yaml   start a stack, wait until every service publishes, supervise
//   naostack sim              the whole stack on the simulator with the monitor
//   naostack preflight        go/no-go per robot before a game
//   naostack deploy [ROBOT..] build, copy, install, restart on the robots
//   naostack played VERSION   record a build that played a test game
//   naostack version          this build's version
#include <sys/signalfd.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "deploy/launcher_dds.hpp"
#include "deploy/preflight.hpp"
#include "deploy/robot_deploy.hpp"
#include "deploy/robots.hpp"
#include "deploy/stack.hpp"
#include "deploy/supervisor.hpp"
#include "services/runtime/host.hpp"

#ifndef NAOSTACK_VERSION
#define NAOSTACK_VERSION "unknown"
#endif
#ifndef NAOSTACK_SOURCE_DIR
#define NAOSTACK_SOURCE_DIR ""
#endif

namespace fs = std::filesystem;
using namespace naostack::deploy;
namespace rt = naostack::runtime;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack COMMAND [options]\n\n"
       "commands:\n"
       "  run STACK.yaml    start the stack's processes, print the time to all ready, restart\n"
       "                    crashed ones (backoff, limit), stop in reverse order on SIGTERM/SIGINT\n"
       "  sim               run config/stacks/sim.yaml: the whole stack on the simulator + monitor\n"
       "  preflight         go/no-go for every robot of config/robots.yaml (exit 1 if any no-go)\n"
       "  deploy [ROBOT..]  build, copy (rsync/ssh), install systemd units or compose, restart\n"
       "  played VERSION    record VERSION as having played a test game (preflight accepts it)\n"
       "  version           print this build's version\n\n"
       "run/sim options:\n"
       "  --robot NAME  --domain N  --config-dir DIR  --bin-dir DIR\n"
       "  --profile loopback|robot  the stack's default profile (a process naming its own keeps it)\n"
       "  --until-ready     exit (stopping everything) once all are ready: 0, or 1 on timeout\n"
       "  --ready-timeout S override the stack's ready_timeout_s\n"
       "preflight options:\n"
       "  --robots FILE  --domain N  --wait S  --target-dir DIR (manifests from a local deploy\n"
       "  target instead of ssh)  --security-dir DIR (the team's, as for deploy; listens with the\n"
       "  laptop's identity there and without security, to hear insecure robots too)\n"
       "deploy options:\n"
       "  --robots FILE  --build-dir DIR  --target-dir DIR (install locally into DIR/<robot>)\n"
       "  --no-build  --no-restart  --dry-run\n"
       "  --security-dir DIR  the team's DDS Security material (made or completed with\n"
       "                    scripts/make-team-certs.sh; default ~/.config/naostack/team<N>-security)\n"
       "  --insecure        no DDS Security (a lab without certificates): every start warns, health\n"
       "                    carries it, preflight says no-go\n";
}

fs::path self_dir()
{
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  std::set<std::string> flags;
};

Args parse_args(int argc, char** argv, int from, const std::set<std::string>& with_value,
                const std::set<std::string>& flags)
{
  Args a;
  for (int i = from; i < argc; ++i) {
    const std::string s = argv[i];
    if (with_value.count(s)) {
      if (i + 1 >= argc) throw std::runtime_error(s + " needs a value");
      a.values[s] = argv[++i];
    } else if (flags.count(s)) {
      a.flags.insert(s);
    } else if (!s.empty() && s[0] == '-') {
      throw std::runtime_error("unknown option " + s);
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

std::set<std::string> known_nodes(const fs::path& bin_dir)
{
  std::set<std::string> out;
  const auto exe = find_executable("naostack-node", bin_dir);
  if (exe.empty()) return out;
  std::istringstream in(capture({exe.string(), "--list"}));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.insert(line);
  }
  return out;
}

int cmd_run(const fs::path& stack_file, const Args& a)
{
  Stack stack = load_stack(stack_file);
  LaunchOptions lo;
  lo.bin_dir = a.values.count("--bin-dir") ? fs::path(a.values.at("--bin-dir")) : self_dir();
  lo.config_dir = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  lo.config_dir = fs::absolute(lo.config_dir);
  lo.profile = a.values.count("--profile") ? a.values.at("--profile") : stack.profile;
  if (a.values.count("--ready-timeout")) stack.ready_timeout_s = std::stod(a.values.at("--ready-timeout"));

  rt::ParticipantOptions po;
  po.profile = lo.profile;
  po.robot = a.values.count("--robot") ? a.values.at("--robot") : stack.robot;
  po.domain = a.values.count("--domain") ? std::stoi(a.values.at("--domain")) : stack.domain;
  po.name = "naostack-launcher";
  po.config_dir = lo.config_dir;

  // Signals are taken by signalfd in the loop; main() blocked them before anything started.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  const int sfd = signalfd(-1, &sigs, SFD_NONBLOCK | SFD_CLOEXEC);

  std::set<std::string> ready_topics;
  for (const auto& p : stack.processes) {
    if (p.ready == ReadyKind::topic) ready_topics.insert(p.ready_topic);
  }
  LauncherDds dds(po, ready_topics);
  // The participant resolved robot and domain (environment, host name): children use the same.
  lo.robot = dds.participant().robot();
  lo.domain = dds.participant().domain();
  Supervisor running(stack, lo, std::cout);
  running.resolve(known_nodes(lo.bin_dir));
  {
    bool network = false;
    for (const auto& p : stack.processes) network = network || network_profile(process_profile(p, lo.profile));
    const char* sec = std::getenv("NAOSTACK_SECURITY_DIR");
    if (network && !(sec && *sec)) {
      std::cout << "naostack: WARNING: DDS Security is off"
                << (std::getenv("NAOSTACK_INSECURE") ? " (deployed --insecure)" : " (no NAOSTACK_SECURITY_DIR)")
                << ": the team-facing processes can be read and fed by anyone on the network; not for a game\n";
    }
  }
  std::cout << "naostack: stack '" << stack.name << "' (" << stack_file.string() << "), robot " << lo.robot
            << ", domain " << lo.domain << ", profile " << lo.profile << "\n";
  std::cout.flush();

  const uint64_t t0 = rt::now_ns();
  running.start(t0);
  uint64_t last_status = 0;
  bool ready_reported = false;
  int rc = 0;
  for (;;) {
    // A stop first: one that came during start-up ends it before anything more is spawned.
    signalfd_siginfo si{};
    if (::read(sfd, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
      std::cout << "naostack: " << strsignal(static_cast<int>(si.ssi_signo)) << ": stopping in reverse order\n";
      break;
    }
    running.step(rt::now_ns(), 20, dds.wake_fd());
    for (const auto& e : dds.take()) {
      if (e.status)
        running.on_service_status(e.service, e.pid, e.stamp_ns);
      else
        running.on_topic_sample(e.topic, e.stamp_ns);
    }
    const uint64_t now = rt::now_ns();
    if (now - last_status >= 1'000'000'000ull) {
      last_status = now;
      dds.publish(stack.name, running.snapshot(now), running.all_ready(), running.all_ready_s());
    }
    if (a.flags.count("--until-ready")) {
      if (running.all_ready_s() > 0 && !ready_reported) {
        ready_reported = true;
        break;
      }
      if ((now - t0) * 1e-9 > stack.ready_timeout_s + 0.5) {
        rc = 1;
        break;
      }
    }
  }
  const auto t_stop = rt::now_ns();
  const int unclean = running.stop_all();
  dds.publish(stack.name, running.snapshot(rt::now_ns()), false, running.all_ready_s());
  std::cout << "naostack: stopped in " << std::fixed << std::setprecision(2) << (rt::now_ns() - t_stop) * 1e-9 << " s";
  if (unclean > 0) {
    // A crash at shutdown is a crash: the caller (systemd, CI, a test) sees it in the exit code.
    std::cout << "; " << unclean << " process(es) did not stop cleanly (see above)";
    rc = 1;
  }
  std::cout << "\n";
  ::close(sfd);
  return rc;
}

std::string utc_now()
{
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

fs::path default_robots(const fs::path& config)
{
  return config / "robots.yaml";
}

int cmd_preflight(const Args& a)
{
  const fs::path config = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  const RobotsFile rf =
      load_robots(a.values.count("--robots") ? fs::path(a.values.at("--robots")) : default_robots(config));
  PreflightInput in;
  in.robots = &rf;
  in.played = load_played(rf.played_builds);
  in.domain = a.values.count("--domain") ? std::stoi(a.values.at("--domain")) : rf.domain;
  const double wait = a.values.count("--wait") ? std::stod(a.values.at("--wait")) : rf.preflight.health_wait_s;
  in.local_config_hash = hash_tree(config, {"robots/"});
  for (const auto& r : rf.robots) in.local_calibration_hash[r.name] = hash_tree(config / "robots" / r.name);

  // Health from every robot's partition, for `wait` seconds (health publishes at 1 Hz).
  rt::Host::block_signals();
  {
    rt::ParticipantOptions po;
    po.domain = in.domain;
    po.name = "naostack-preflight";
    po.config_dir = config;
    if (a.values.count("--profile")) po.profile = a.values.at("--profile");
    // Secured robots are heard with the laptop's identity (NAOSTACK_SECURITY_DIR, else the team's
    // material deploy made), insecure ones only by a participant without security: both listen.
    rt::ParticipantOptions secured = po;
    const char* env_dir = std::getenv("NAOSTACK_SECURITY_DIR");
    if (!(env_dir && *env_dir)) {
      const fs::path dir =
          a.values.count("--security-dir") ? fs::path(a.values.at("--security-dir")) : default_security_dir(rf);
      if (fs::exists(dir / (std::string(kLaptopIdentity) + ".pem"))) {
        secured.security_dir = dir;
        secured.security_identity = kLaptopIdentity;
      }
    }
    const bool from_env = env_dir && *env_dir;  // then `p` below is the secured one, and the only one
    if (!from_env && secured.security_dir.empty()) {
      std::cout << "preflight: no laptop identity (naostack deploy makes it): secured robots are not heard\n";
    }
    rt::Participant p(po);
    std::unique_ptr<rt::Participant> ps;
    if (!from_env && !secured.security_dir.empty()) ps = std::make_unique<rt::Participant>(secured);
    std::mutex mu, node_mu;
    std::map<std::string, std::pair<HealthReport, uint64_t>> got;
    rt::TopicCounter counter, counter_s;
    // `p` (plain) only hears robots without DDS Security: whatever they claim, they are insecure.
    auto on_health = [&](const nao::RobotHealth& h, bool heard_plain) {
      HealthReport r;
      r.robot_name = h.robot_name();
      r.player = h.player_number();
      r.team = h.team_number();
      r.battery_charge = h.battery_charge();
      r.battery_charging = h.battery_charging();
      for (int j = 0; j < 25; ++j) r.joint_temperature_c[j] = h.joint_temperature_c()[j];
      r.software_version = h.software_version();
      r.config_hash = h.config_hash();
      r.warnings = h.warnings();
      r.insecure = h.insecure() || heard_plain;
      for (size_t c = 0; c < 2; ++c) r.field_color_confidence[c] = h.field_color_confidence()[c];
      for (const auto& w : h.warning_names()) r.warning_names.push_back(w.to_string());
      std::lock_guard lock(mu);
      got[r.robot_name] = {r, rt::now_ns()};
    };
    // Without a laptop identity NAOSTACK_SECURITY_DIR may still have made `p` secure.
    rt::Subscription<nao::RobotHealth> sub(
        p, naostack::topics::health, naostack::topics::health.profile, counter, node_mu,
        [&](const nao::RobotHealth& h, const eprosima::fastdds::dds::SampleInfo&) { on_health(h, !p.secure()); }, "*");
    std::unique_ptr<rt::Subscription<nao::RobotHealth>> sub_s;
    if (ps) {
      sub_s = std::make_unique<rt::Subscription<nao::RobotHealth>>(
          *ps, naostack::topics::health, naostack::topics::health.profile, counter_s, node_mu,
          [&](const nao::RobotHealth& h, const eprosima::fastdds::dds::SampleInfo&) { on_health(h, false); }, "*");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    std::lock_guard lock(mu);
    const uint64_t now = rt::now_ns();
    for (auto& [name, v] : got) {
      v.first.age_s = (now - v.second) * 1e-9;
      in.health[name] = v.first;
    }
  }
  // Manifests: from a local deploy target, or over ssh.
  for (const auto& r : rf.robots) {
    std::string text;
    int status = 0;
    if (a.values.count("--target-dir")) {
      std::ifstream f(fs::path(a.values.at("--target-dir")) / r.name / "manifest.yaml");
      if (f)
        text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
      else
        in.manifest_errors[r.name] = "no manifest.yaml in " + a.values.at("--target-dir") + "/" + r.name;
    } else {
      text = capture({"ssh", "-o", "ConnectTimeout=2", "-o", "BatchMode=yes", rf.ssh_user + "@" + r.address, "cat",
                      rf.prefix + "/manifest.yaml"},
                     &status);
      if (status != 0) in.manifest_errors[r.name] = "ssh " + rf.ssh_user + "@" + r.address + " failed";
    }
    in.manifests[r.name] = text.empty() ? std::nullopt : parse_manifest(text);
    if (!text.empty() && !in.manifests[r.name]) in.manifest_errors[r.name] = "manifest.yaml does not parse";
  }
  const auto verdicts = evaluate(in);
  std::cout << "preflight: " << rf.robots.size() << " robots of team " << rf.team_number << ", DDS domain " << in.domain
            << ", " << in.played.size() << " builds played before\n"
            << format(verdicts);
  for (const auto& v : verdicts) {
    if (!v.go) return 1;
  }
  return 0;
}

int cmd_deploy(const Args& a)
{
  DeployOptions o;
  o.source_dir = NAOSTACK_SOURCE_DIR;
  o.config_dir = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  o.build_dir = a.values.count("--build-dir") ? fs::path(a.values.at("--build-dir")) : self_dir().parent_path();
  if (a.values.count("--target-dir")) o.target_dir = a.values.at("--target-dir");
  o.robots = a.positional;
  o.build = !a.flags.count("--no-build");
  o.restart = !a.flags.count("--no-restart");
  o.dry_run = a.flags.count("--dry-run") > 0;
  o.insecure = a.flags.count("--insecure") > 0;
  if (a.values.count("--security-dir")) o.security_dir = a.values.at("--security-dir");
  o.version = NAOSTACK_VERSION;
  o.deployed_at = utc_now();
  const RobotsFile rf =
      load_robots(a.values.count("--robots") ? fs::path(a.values.at("--robots")) : default_robots(o.config_dir));
  return run_deploy(rf, o, std::cout);
}

int cmd_played(const Args& a)
{
  const fs::path config = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  const RobotsFile rf =
      load_robots(a.values.count("--robots") ? fs::path(a.values.at("--robots")) : default_robots(config));
  if (a.positional.size() != 1) throw std::runtime_error("played needs one VERSION");
  PlayedBuild b{a.positional[0], utc_now(), a.values.count("--note") ? a.values.at("--note") : ""};
  append_played(rf.played_builds, b);
  std::cout << "played: " << b.version << " recorded in " << rf.played_builds.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  // First of all: a SIGINT/SIGTERM from now on waits for `run`/`sim` to collect it (the stop in
  // reverse order); it never kills the launcher half-started with its children left behind.
  // Every thread started later inherits the mask.
  rt::Host::block_signals();
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  const std::set<std::string> common = {"--robot",      "--domain",        "--profile", "--config-dir",
                                        "--bin-dir",    "--ready-timeout", "--robots",  "--wait",
                                        "--target-dir", "--build-dir",     "--note",    "--security-dir"};
  const std::set<std::string> flags = {"--until-ready", "--no-build", "--no-restart", "--dry-run", "--insecure"};
  try {
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      usage(std::cout);
      return 0;
    }
    if (cmd == "version" || cmd == "--version") {
      std::cout << NAOSTACK_VERSION << "\n";
      return 0;
    }
    const Args a = parse_args(argc, argv, 2, common, flags);
    if (cmd != "run" && cmd != "sim") {
      // Commands that do not collect the signals stop on them as any program does (a pending one
      // is delivered now).
      sigset_t stop;
      sigemptyset(&stop);
      sigaddset(&stop, SIGINT);
      sigaddset(&stop, SIGTERM);
      pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
    }
    if (cmd == "run") {
      if (a.positional.size() != 1) throw std::runtime_error("run needs one stack file");
      return cmd_run(a.positional[0], a);
    }
    if (cmd == "sim") {
      const fs::path config = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
      return cmd_run(config / "stacks" / "sim.yaml", a);
    }
    if (cmd == "preflight") return cmd_preflight(a);
    if (cmd == "deploy") return cmd_deploy(a);
    if (cmd == "played") return cmd_played(a);
    std::cerr << "naostack: unknown command '" << cmd << "'\n";
    usage(std::cerr);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "naostack: " << e.what() << "\n";
    return 1;
  }
}
