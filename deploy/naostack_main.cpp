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
#include "deploy/replace.hpp"
#include "deploy/robot_deploy.hpp"
#include "deploy/robots.hpp"
#include "deploy/stack.hpp"
#include "deploy/supervisor.hpp"
#include "services/runtime/host.hpp"
#include "services/team_comm/listener.hpp"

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
       "  replace ROBOT     give a running robot a player number (default: its robots.yaml one) and\n"
       "                    take it from the robot that has it; prints when health, GameController\n"
       "                    returns and team messages carry it\n"
       "  version           print this build's version\n\n"
       "run/sim options:\n"
       "  --robot NAME  --domain N  --config-dir DIR  --bin-dir DIR\n"
       "  --profile loopback|robot  the stack's default profile (a process naming its own keeps it)\n"
       "  --until-ready     exit (stopping everything) once all are ready: 0, or 1 on timeout\n"
       "  --game-mode       no DDS leaves the machine (SPL games): every process on loopback; the\n"
       "                    monitor shows the robots from their team messages only\n"
       "  --ready-timeout S override the stack's ready_timeout_s\n"
       "preflight options:\n"
       "  --robots FILE  --domain N  --wait S  --target-dir DIR (manifests from a local deploy\n"
       "  target instead of ssh)  --security-dir DIR (the team's, as for deploy; listens with the\n"
       "  laptop's identity there and without security, to hear insecure robots too)\n"
       "replace options:\n"
       "  --player N  --goalkeeper | --field-player  --robots FILE  --domain N  --wait S (give up\n"
       "  after, default 10)  --listen S (team/health round first, default 1.2)  --security-dir DIR\n"
       "  --team-port N (team messages heard on; default 10000 + team)\n"
       "deploy options:\n"
       "  --robots FILE  --build-dir DIR  --target-dir DIR (install locally into DIR/<robot>)\n"
       "  --no-build  --no-restart  --dry-run\n"
       "  --security-dir DIR  the team's DDS Security material (made or completed with\n"
       "                    scripts/make-team-certs.sh; default ~/.config/naostack/team<N>-security)\n"
       "  --insecure        no DDS Security (a lab without certificates): every start warns, health\n"
       "                    carries it, preflight says no-go\n";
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
  lo.bin_dir = a.values.count("--bin-dir") ? fs::path(a.values.at("--bin-dir")) : rt::executable_dir();
  lo.config_dir = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  lo.config_dir = fs::absolute(lo.config_dir);
  lo.profile = a.values.count("--profile") ? a.values.at("--profile") : stack.profile;
  // Game mode: the stack says so, --game-mode, or the robot's deploy (NAOSTACK_GAME_MODE=1 in
  // robot.env, robots.yaml `game_mode: true`).
  const char* gm = std::getenv("NAOSTACK_GAME_MODE");
  lo.game_mode = stack.game_mode || a.flags.count("--game-mode") || (gm && std::string(gm) == "1");
  if (lo.game_mode) lo.profile = "loopback";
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

// The laptop's participants on the team's domain: `plain` (secure only when NAOSTACK_SECURITY_DIR
// says so) hears robots without DDS Security, `secured` (the laptop's identity from the team's
// material deploy made, where there is one) the secured robots. preflight and replace use both.
struct LaptopParticipants {
  std::unique_ptr<rt::Participant> plain;
  std::unique_ptr<rt::Participant> secured;

  LaptopParticipants(const RobotsFile& rf, const Args& a, const fs::path& config, int domain, const std::string& name)
  {
    rt::ParticipantOptions po;
    po.domain = domain;
    po.name = name;
    po.robot = "laptop";
    po.config_dir = config;
    if (a.values.count("--profile")) po.profile = a.values.at("--profile");
    rt::ParticipantOptions sec = po;
    const char* env_dir = std::getenv("NAOSTACK_SECURITY_DIR");
    const bool from_env = env_dir && *env_dir;  // then `plain` is the secured one, and the only one
    if (!from_env) {
      const fs::path dir =
          a.values.count("--security-dir") ? fs::path(a.values.at("--security-dir")) : default_security_dir(rf);
      if (fs::exists(dir / (std::string(kLaptopIdentity) + ".pem"))) {
        sec.security_dir = dir;
        sec.security_identity = kLaptopIdentity;
      }
    }
    if (!from_env && sec.security_dir.empty()) {
      std::cout << name << ": no laptop identity (naostack deploy makes it): secured robots are not heard\n";
    }
    plain = std::make_unique<rt::Participant>(po);
    if (!from_env && !sec.security_dir.empty()) secured = std::make_unique<rt::Participant>(sec);
  }
  std::vector<rt::Participant*> all()
  {
    std::vector<rt::Participant*> out{plain.get()};
    if (secured) out.push_back(secured.get());
    return out;
  }
};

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
    LaptopParticipants lp(rf, a, config, in.domain, "naostack-preflight");
    rt::Participant& p = *lp.plain;
    rt::Participant* ps = lp.secured.get();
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

// Waits for a team message of one player from one address (the robot's, from robots.yaml; any
// address when the robot runs on this machine). Only listens.
class TeamMessageWatch {
public:
  TeamMessageWatch(int team, int port) : listener_(static_cast<uint8_t>(team), static_cast<uint16_t>(port)) {}
  void expect(int player, const std::string& address)
  {
    player_ = player;
    address_ = address;
  }
  // True when such a message arrived within timeout_ms.
  bool poll(int timeout_ms)
  {
    const auto h = listener_.poll(timeout_ms, rt::now_ns() * 1e-9);
    if (!h) return false;
    ++heard_;
    if (!h->result.ok()) return false;
    const bool local = address_.rfind("127.", 0) == 0 || h->address.rfind("127.", 0) == 0;
    return h->result.message.player == player_ && (local || h->address == address_);
  }
  std::string status() const { return std::to_string(heard_) + " heard on port " + std::to_string(listener_.port()); }

private:
  naostack::team_comm::TeamListener listener_;
  int player_ = 0;
  std::string address_;
  uint64_t heard_ = 0;
};

// naostack replace ROBOT [--player N]: the robot takes the number (and keeps goal if the one it
// replaces did), every other robot reporting that number gives it up; then waits until the
// robot's team/health, its GameController returns (game/state's return_player_number with a
// return sent since) and its team messages carry the number, and prints each time.
int cmd_replace(const Args& a)
{
  const uint64_t t0 = rt::now_ns();
  if (a.positional.size() != 1) throw std::runtime_error("replace needs one robot name (naostack replace ROBOT)");
  const fs::path config = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  const RobotsFile rf =
      load_robots(a.values.count("--robots") ? fs::path(a.values.at("--robots")) : default_robots(config));
  ReplaceRequest req;
  req.robot = a.positional[0];
  if (a.values.count("--player")) req.player = std::stoi(a.values.at("--player"));
  if (a.flags.count("--goalkeeper")) req.goalkeeper = true;
  if (a.flags.count("--field-player")) req.goalkeeper = false;
  if (!rf.find(req.robot)) throw std::runtime_error(rf.file.string() + ": no robot '" + req.robot + "'");
  const int domain = a.values.count("--domain") ? std::stoi(a.values.at("--domain")) : rf.domain;
  const double timeout_s = a.values.count("--wait") ? std::stod(a.values.at("--wait")) : 10.0;

  rt::Host::block_signals();
  LaptopParticipants lp(rf, a, config, domain, "naostack-replace");
  std::mutex mu, node_mu;
  std::map<std::string, ReportedIdentity> reported;
  IdentityChange want;
  bool sent = false;
  uint32_t revision_before = 0;
  uint64_t t_health = 0, t_returns = 0, t_team = 0;
  bool heard_gc = false;
  uint32_t returns_at_number = 0;
  bool saw_number_in_state = false;
  std::vector<std::unique_ptr<rt::TopicCounter>> counters;
  std::vector<std::unique_ptr<rt::Subscription<nao::RobotHealth>>> health_subs;
  std::vector<std::unique_ptr<rt::Subscription<nao::GameState>>> state_subs;
  std::vector<std::unique_ptr<rt::Publication<nao::IdentityRequest>>> writers;
  for (rt::Participant* p : lp.all()) {
    counters.push_back(std::make_unique<rt::TopicCounter>());
    health_subs.push_back(std::make_unique<rt::Subscription<nao::RobotHealth>>(
        *p, naostack::topics::health, naostack::topics::health.profile, *counters.back(), node_mu,
        [&](const nao::RobotHealth& h, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard lock(mu);
          const std::string name = h.robot_name().to_string();
          reported[name] = {h.team_number(), h.player_number(), h.goalkeeper(), h.identity_revision()};
          if (sent && name == want.robot && !t_health && h.team_number() == want.team &&
              h.player_number() == want.player && h.identity_revision() != revision_before)
            t_health = rt::now_ns();
        },
        "*"));
    counters.push_back(std::make_unique<rt::TopicCounter>());
    state_subs.push_back(std::make_unique<rt::Subscription<nao::GameState>>(
        *p, naostack::topics::game_state, naostack::topics::game_state.profile, *counters.back(), node_mu,
        [&](const nao::GameState& s, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard lock(mu);
          heard_gc = true;
          if (!sent || t_returns) return;
          if (s.return_team_number() != want.team || s.return_player_number() != want.player) return;
          if (!saw_number_in_state) {
            saw_number_in_state = true;
            returns_at_number = s.returns_sent();
          } else if (s.returns_sent() > returns_at_number) {
            t_returns = rt::now_ns();
          }
        },
        req.robot));
    counters.push_back(std::make_unique<rt::TopicCounter>());
    writers.push_back(std::make_unique<rt::Publication<nao::IdentityRequest>>(*p, naostack::topics::identity_request,
                                                                              "", *counters.back()));
  }
  TeamMessageWatch team_watch(rf.team_number,
                              a.values.count("--team-port") ? std::stoi(a.values.at("--team-port")) : 0);
  uint32_t next_id = static_cast<uint32_t>(rt::now_ns() / 1000000);
  auto request = [&](const IdentityChange& c) {
    nao::IdentityRequest r;
    r.robot_name(c.robot);
    r.team_number(static_cast<uint8_t>(c.team));
    r.player_number(static_cast<uint8_t>(c.player));
    r.goalkeeper(c.goalkeeper);
    r.request_id(++next_id);
    r.requested_by("naostack replace");
    for (auto& w : writers) w->publish(r);
    std::cout << "replace: " << c.robot << " -> " << (c.player ? "player " + std::to_string(c.player) : "no number")
              << (c.goalkeeper ? " (goalkeeper)" : "") << ", team " << c.team << "\n";
  };
  // One round of team/health (1 Hz) to know who holds the number now.
  const double listen_s = a.values.count("--listen") ? std::stod(a.values.at("--listen")) : 1.2;
  std::this_thread::sleep_for(std::chrono::duration<double>(listen_s));
  std::set<std::string> given_up;
  {
    std::lock_guard lock(mu);
    want = replacement_for(rf, req, reported);
    revision_before = reported.count(want.robot) ? reported[want.robot].revision : 0;
    if (!reported.count(want.robot))
      std::cout << "replace: no team/health from " << want.robot << " yet (not running, or another domain?)\n";
    sent = true;
  }
  request(want);
  team_watch.expect(want.player, rf.find(want.robot)->address);
  const uint64_t deadline = rt::now_ns() + static_cast<uint64_t>(timeout_s * 1e9);
  while (rt::now_ns() < deadline) {
    std::vector<IdentityChange> ups;
    {
      std::lock_guard lock(mu);
      for (auto& g : give_ups(want, reported)) {
        if (given_up.insert(g.robot).second) ups.push_back(g);
      }
    }
    for (const auto& g : ups) request(g);
    if (!t_team && team_watch.poll(50)) t_team = rt::now_ns();
    if (t_team) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard lock(mu);
    // Without any game/state from the robot within 3 s there is no GameController to wait for.
    const bool no_gc = !heard_gc && rt::now_ns() - t0 > static_cast<uint64_t>((listen_s + 3.0) * 1e9);
    if (t_health && t_team && (t_returns || no_gc)) break;
  }
  std::lock_guard lock(mu);
  auto show = [&](const char* what, uint64_t t, const std::string& missing) {
    std::cout << "  " << std::left << std::setw(24) << what;
    if (t)
      std::cout << std::fixed << std::setprecision(2) << (t - t0) * 1e-9 << " s\n";
    else
      std::cout << missing << "\n";
  };
  std::cout << "replace: " << want.robot << " is player " << want.player << " of team " << want.team
            << "; times from the command:\n";
  show("team/health", t_health, "not within " + std::to_string(timeout_s) + " s");
  show("GameController returns", t_returns,
       heard_gc ? "not within the wait" : "no GameController heard (game/state of " + want.robot + ")");
  show("team messages", t_team, "not within the wait (" + team_watch.status() + ")");
  const uint64_t all = std::max({t_health, t_returns, t_team});
  const bool ok = t_health && t_team && (t_returns || !heard_gc);
  if (ok)
    std::cout << "  all                     " << std::fixed << std::setprecision(2) << (all - t0) * 1e-9 << " s\n";
  return ok ? 0 : 1;
}

int cmd_deploy(const Args& a)
{
  DeployOptions o;
  o.source_dir = NAOSTACK_SOURCE_DIR;
  o.config_dir = a.values.count("--config-dir") ? fs::path(a.values.at("--config-dir")) : rt::config_dir();
  o.build_dir =
      a.values.count("--build-dir") ? fs::path(a.values.at("--build-dir")) : rt::executable_dir().parent_path();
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
  const std::set<std::string> common = {"--robot",      "--domain",        "--profile",  "--config-dir",
                                        "--bin-dir",    "--ready-timeout", "--robots",   "--wait",
                                        "--target-dir", "--build-dir",     "--note",     "--security-dir",
                                        "--player",     "--listen",        "--team-port"};
  const std::set<std::string> flags = {"--until-ready", "--no-build",   "--no-restart",   "--dry-run",
                                       "--insecure",    "--goalkeeper", "--field-player", "--game-mode"};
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
    if (cmd == "replace") return cmd_replace(a);
    std::cerr << "naostack: unknown command '" << cmd << "'\n";
    usage(std::cerr);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "naostack: " << e.what() << "\n";
    return 1;
  }
}
