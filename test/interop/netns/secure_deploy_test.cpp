// Secure by default (issue 23), on three hosts made by the test: a "robot", the team's "laptop" and
// an "intruder" network namespace on one link (a bridge in a fourth namespace, veth pairs,
// 10.214.<n>.1/.2/.3). The robot runs the robot stack as `naostack deploy --target-dir` installs
// it (binaries, config, the robot's identity, robot.env), started like the systemd unit does
// (`naostack run $NAOSTACK_STACK` with robot.env's environment), with the simulator standing in
// for the NAO's LoLA and cameras. The intruder knows the robot's address, domain and name.
//  - Deployed with DDS Security (the default): the intruder's nao/joint_command and nao/leds,
//    without certificates and with another team's, are never counted by hal_nao and the simulated
//    joints do not move, while the robot's own command does move them; the laptop (its identity
//    from the same deploy) sees team/health, thumbnails and perception.
//  - The intruder floods discovery with fake participants for 30 s: hal_nao misses no LoLA reply
//    and the robot's processes stay within a memory bound.
//  - Deployed --insecure: still nothing of the intruder reaches hal_nao (robot-local profile),
//    every start warns, health says insecure, the laptop's monitor shows it and preflight says
//    no-go; the same flood stays bounded by the participant profile's resource limits.
// Needs root (ip netns); skips only where namespaces cannot be made.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "test/support/netns.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::sh;

namespace {

std::map<std::string, std::string> read_env_file(const fs::path& p)
{
  std::map<std::string, std::string> out;
  std::istringstream in(test::read_file(p));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return out;
}

// hal_nao's received count of `topic` in the newest nao/service_status line of `out`; -1: none.
long long hal_count(const std::string& out, const std::string& topic)
{
  const auto p = out.rfind("\"service\":\"hal_nao\"");
  if (p == std::string::npos) return -1;
  const auto line_end = out.find('\n', p);
  const std::string line = out.substr(p, line_end == std::string::npos ? std::string::npos : line_end - p);
  const std::regex re("\"topic\":\"" + topic + "\",\"output\":false,\"rate_hz\":[^,]*,\"count\":([0-9]+)");
  std::smatch m;
  return std::regex_search(line, m, re) ? std::stoll(m[1]) : -1;
}

// The joints naostack-sim leaves to LoLA's joint model (they follow the commands hal_nao sends):
// the arms and hands. Head and legs follow the simulated world (sim/app/sim_node.cpp).
constexpr size_t kCommandedJoints[] = {2, 3, 4, 5, 6, 18, 19, 20, 21, 22, 23, 24};

std::vector<double> last_array(const std::string& out, const std::string& key)
{
  std::vector<double> v;
  const auto p = out.rfind("\"" + key + "\":[");
  if (p == std::string::npos) return v;
  std::istringstream in(out.substr(p + key.size() + 4, out.find(']', p) - p - key.size() - 4));
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::stod(item));
  return v;
}

long long last_number(const std::string& out, const std::string& key)
{
  const std::regex re("\"" + key + "\": ?([0-9]+)");
  long long v = -1;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it) {
    v = std::stoll((*it)[1]);
  }
  return v;
}

// Resident memory (kB) of every process whose executable lies under `prefix`, by pid; `names`
// gets each one's command line (arguments joined by spaces).
std::map<pid_t, long> rss_under(const fs::path& prefix, std::map<pid_t, std::string>* names = nullptr)
{
  std::map<pid_t, long> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code ec;
    const auto exe = fs::read_symlink(e.path() / "exe", ec);
    if (ec || exe.string().rfind(prefix.string(), 0) != 0) continue;
    if (names) {
      std::string cmd = test::read_file(e.path() / "cmdline");
      std::replace(cmd.begin(), cmd.end(), '\0', ' ');
      while (!cmd.empty() && cmd.back() == ' ') cmd.pop_back();
      (*names)[std::stoi(name)] = cmd;
    }
    std::ifstream status(e.path() / "status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("VmRSS:", 0) == 0) out[std::stoi(name)] = std::stol(line.substr(6));
    }
  }
  return out;
}

// A Cyclone DDS configuration like config/qos/cyclone-loopback.xml on interface `dev` with the
// unicast peer `peer`, and DDS Security with identity `identity` of `pki` when given (Debian's
// Cyclone security plugins). Written to `path`; returns its URI.
std::string cyclone_config(const fs::path& path, const std::string& dev, const std::string& peer, const fs::path& pki,
                           const std::string& identity)
{
  std::string xml = test::read_file(std::string(std::getenv("NAOSTACK_CONFIG_DIR")) + "/qos/cyclone-loopback.xml");
  xml.replace(xml.find("name=\"lo\""), 9, "name=\"" + dev + "\"");
  xml.replace(xml.find("Address=\"127.0.0.1\""), 19, "Address=\"" + peer + "\"");
  if (!pki.empty()) {
    const std::string lib = "/usr/lib/x86_64-linux-gnu/libddsc0debian/";
    const auto f = [&](const std::string& n) { return "file:" + (pki / n).string(); };
    const std::string sec =
        "    <Security>\n      <Authentication>\n        <Library path=\"" + lib +
        "libdds_security_auth.so\" initFunction=\"init_authentication\" "
        "finalizeFunction=\"finalize_authentication\"/>\n        <IdentityCA>" +
        f("ca.pem") + "</IdentityCA>\n        <IdentityCertificate>" + f(identity + ".pem") +
        "</IdentityCertificate>\n        <PrivateKey>" + f(identity + "_key.pem") +
        "</PrivateKey>\n      </Authentication>\n      <AccessControl>\n        <Library path=\"" + lib +
        "libdds_security_ac.so\" initFunction=\"init_access_control\" "
        "finalizeFunction=\"finalize_access_control\"/>\n        <Governance>" +
        f("governance.p7s") + "</Governance>\n        <PermissionsCA>" + f("ca.pem") +
        "</PermissionsCA>\n        <Permissions>" + f(identity + "_permissions.p7s") +
        "</Permissions>\n      </AccessControl>\n      <Cryptographic>\n        <Library path=\"" + lib +
        "libdds_security_crypto.so\" initFunction=\"init_crypto\" "
        "finalizeFunction=\"finalize_crypto\"/>\n      </Cryptographic>\n    </Security>\n";
    xml.replace(xml.find("  </Domain>"), 0, sec);
  }
  std::ofstream(path) << xml;
  return "file://" + path.string();
}

// A valid joint command (stiffness within 0..1, which hal_nao requires) for the left shoulder
// pitch: naostack-cyclone-peer's joint mode, at 100 Hz.
std::vector<std::string> shoulder_command(double position_rad)
{
  return {test::bin("naostack-cyclone-peer"),
          "joint",
          "--joint",
          "2",
          "--position",
          std::to_string(position_rad),
          "--stiffness",
          "0.9",
          "--rate",
          "100",
          "--duration",
          "60"};
}

class SecureDeploy : public ::testing::Test {
protected:
  void SetUp() override
  {
    lan_ = std::make_unique<test::Lan>();
    if (!lan_->unavailable().empty()) GTEST_SKIP() << lan_->unavailable();
    robot_ = lan_->add_host("r");
    laptop_ = lan_->add_host("l");
    intruder_ = lan_->add_host("i");
    ASSERT_TRUE(lan_->error().empty()) << lan_->error();
    domain_ = test::domain();
    bin_ = fs::path(test::bin("naostack")).parent_path();
    home_ = tmp_.path();
    socket_ = (tmp_ / "lola.sock").string();
  }
  void TearDown() override
  {
    // Processes first (they hold the namespaces' sockets), then the namespaces: the LAN kills
    // whatever the launcher left behind (a child that ignored its SIGTERM outlives a killed
    // launcher, parent 1: seen once, still running half an hour later) with its namespace.
    stack_.reset();
    sim_.reset();
    lan_.reset();
  }

  using Host = test::Lan::Host;

  std::vector<std::string> in(const Host& h, std::vector<std::string> argv) const
  {
    return lan_->in(h, std::move(argv));
  }

  // The team's config (the repository's, with this test's robots file and calibration overlay)
  // deployed to the target folder with `naostack deploy`, as for an SD card.
  void deploy(bool insecure)
  {
    const fs::path config = tmp_ / "config";
    fs::copy(std::getenv("NAOSTACK_CONFIG_DIR"), config, fs::copy_options::recursive);
    std::ofstream(config / "robots.yaml")
        << "team_number: 5\ndomain: " << domain_ << "\nstack: stacks/robot.yaml\n"
        << "network: {subnet: " << robot_.ip.substr(0, robot_.ip.rfind('.')) << ".0/24, install: systemd}\n"
        << "played_builds: played_builds.yaml\npreflight: {health_wait_s: 4.0}\n"
        << "robots:\n  - {name: " << robot_name_ << ", address: " << robot_.ip << ", player: 1}\n";
    // The simulator is this robot's LoLA and cameras: hal_nao on its socket, the camera node with
    // no camera of its own, the logger into this test's folder.
    const fs::path cal = config / "robots" / robot_name_;
    fs::create_directories(cal);
    std::ofstream(cal / "hal_nao.yaml") << "socket_path: " << socket_ << "\n";
    std::ofstream(cal / "camera.yaml") << "upper: {enabled: false}\nlower: {enabled: false}\n";
    std::ofstream(cal / "logger.yaml") << "directory: " << (tmp_ / "logs").string() << "\nbuffer_mb: 32\n";
    fs::create_directories(tmp_ / "logs");
    std::vector<std::string>
        argv{(bin_ / "naostack").string(), "deploy",       "--no-build",    "--no-restart", "--build-dir",
             bin_.parent_path().string(),  "--config-dir", config.string(), "--target-dir", (tmp_ / "target").string()};
    if (insecure) argv.push_back("--insecure");
    Process d(argv, {{"HOME", home_.string()}}, {.merge_stderr = true});
    ASSERT_EQ(d.wait(120s), 0) << d.out();
    deploy_log_ = d.out();
    prefix_ = tmp_ / "target" / robot_name_;
    robot_env_ = read_env_file(prefix_ / "share/naostack/identity/robot.env");
    team_dir_ = home_ / ".config/naostack/team5-security";
  }

  // The simulator and the installed stack in the robot's namespace, as the systemd unit starts it:
  // robot.env's environment, no config folder given (the installed one is found next to bin/).
  void start_robot()
  {
    auto env = robot_env_;
    // Cameras at 10 Hz: enough for perception and thumbnails, less load on a shared machine.
    tmp_.write("sim-overlay/sim.yaml", "camera:\n  rate_hz: 10.0\n");
    sim_ = std::make_unique<Process>(in(robot_, {test::bin("naostack-sim"), "--lola-socket", socket_, "--robot",
                                                 robot_name_, "--overlay", (tmp_ / "sim-overlay").string()}),
                                     env);
    ASSERT_TRUE(test::wait_until([&] { return fs::exists(socket_); }, 20s)) << sim_->err();
    stack_ =
        std::make_unique<Process>(in(robot_, {"/usr/bin/env", "-u", "NAOSTACK_CONFIG_DIR", "-u",
                                              "FASTRTPS_DEFAULT_PROFILES_FILE", (prefix_ / "bin/naostack").string(),
                                              "run", robot_env_.at("NAOSTACK_STACK")}),
                                  env, test::Stdio{.merge_stderr = true});
    // hal_nao and health must be up; the rest is waited for but not required here: the stack runs
    // the logger at nice 19, and on a loaded machine it may take minutes to publish (what this
    // test needs from it, thumbnails, is asserted where it is needed).
    for (const char* p : {"'hal_nao' ready in", "'health' ready in"}) {
      ASSERT_GE(stack_->wait_for(p, 150s), 0) << stack_->out();
    }
    stack_->wait_for("all ready in", 60s);
  }

  // A robot-local observer on the robot (robot's identity when it has one).
  std::unique_ptr<Process> on_robot(std::vector<std::string> args)
  {
    args.insert(args.begin(), test::bin("naostack-topic"));
    return std::make_unique<Process>(in(robot_, args), robot_env_);
  }

  std::map<std::string, std::string> laptop_env(bool secured) const
  {
    std::map<std::string, std::string> e{{"NAOSTACK_DOMAIN", std::to_string(domain_)},
                                         {"NAOSTACK_ROBOT", "laptop"},
                                         {"NAOSTACK_PEERS", robot_.ip},
                                         {"HOME", home_.string()}};
    if (secured) {
      const auto l = read_env_file(team_dir_ / "laptop.env");
      e.insert(l.begin(), l.end());
    }
    return e;
  }

  // The intruder: knows the robot's address, domain and name; `pki` its own security material.
  std::map<std::string, std::string> intruder_env(const fs::path& pki = {}) const
  {
    std::map<std::string, std::string> e{{"NAOSTACK_DOMAIN", std::to_string(domain_)},
                                         {"NAOSTACK_ROBOT", robot_name_},
                                         {"NAOSTACK_PEERS", robot_.ip}};
    if (!pki.empty()) {
      e["NAOSTACK_SECURITY_DIR"] = pki.string();
      e["NAOSTACK_SECURITY_IDENTITY"] = robot_name_;  // another team's certificate, our robot's name
    }
    return e;
  }

  // hal_nao's received counts of both actuator topics, from its next nao/service_status.
  std::pair<long long, long long> hal_counts()
  {
    auto echo = on_robot({"echo", "nao/service_status", "--count", "40", "--timeout", "15"});
    std::pair<long long, long long> c{-1, -1};
    test::wait_until(
        [&] {
          const auto out = echo->out();
          c = {hal_count(out, "nao/joint_command"), hal_count(out, "nao/leds")};
          return c.first >= 0 && c.second >= 0;
        },
        15s);
    return c;
  }

  std::vector<double> joint_positions()
  {
    auto echo = on_robot({"echo", "nao/sensors", "--count", "3", "--timeout", "15"});
    echo->wait(20s);
    return last_array(echo->out(), "position_rad");
  }

  // hal_nao's frames and missed replies from its next nao/hal_status.
  std::pair<long long, long long> hal_frames()
  {
    auto echo = on_robot({"echo", "nao/hal_status", "--count", "1", "--timeout", "15"});
    echo->wait(20s);
    return {last_number(echo->out(), "frames"), last_number(echo->out(), "missed_replies")};
  }

  // What the intruder sends must not reach hal_nao: both commands without certificates and with
  // another team's; the simulated joints stay where hal_nao holds them.
  void intruder_moves_nothing(bool also_other_team)
  {
    // hal_nao holds, then sits down when no command comes (safety); wait until it has sat.
    ASSERT_TRUE(test::wait_until([&] { return last_number(hal_status_text(), "safety_state") == 3; }, 30s))
        << "hal_nao never reached its resting state:\n"
        << stack_->out().substr(0, 3000);
    const auto rest = joint_positions();
    ASSERT_EQ(rest.size(), 25u);
    std::vector<std::map<std::string, std::string>> intruders{intruder_env()};
    if (also_other_team) {
      ASSERT_EQ(sh("bash " + std::string(std::getenv("NAOSTACK_CONFIG_DIR")) + "/../scripts/make-team-certs.sh " +
                   (tmp_ / "rogue").string() + " team9 " + robot_name_),
                0);
      intruders.push_back(intruder_env(tmp_ / "rogue"));
    }
    for (const auto& env : intruders) {
      const bool certs = env.count("NAOSTACK_SECURITY_DIR") > 0;
      SCOPED_TRACE(certs ? "intruder with another team's certificates" : "intruder without certificates");
      const auto topic = test::bin("naostack-topic");
      Process cmd(in(intruder_, {topic, "pub", "nao/joint_command", "--rate", "50", "--profile", "robot"}), env);
      // And a command hal_nao would carry out (the pattern above has stiffness beyond 0..1), from
      // Cyclone DDS: LShoulderPitch to 1.2 rad.
      auto cenv = env;
      cenv["CYCLONEDDS_URI"] = cyclone_config(tmp_ / (certs ? "cyc-rogue.xml" : "cyc-plain.xml"), intruder_.dev,
                                              robot_.ip, certs ? tmp_ / "rogue" : fs::path(), robot_name_);
      Process valid(in(intruder_, shoulder_command(1.2)), cenv);
      Process leds(in(intruder_, {topic, "pub", "nao/leds", "--rate", "20", "--profile", "robot"}), env);
      // Long enough for discovery (initial announcements, and a handshake where there is one).
      std::this_thread::sleep_for(12s);
      EXPECT_TRUE(cmd.running() && leds.running() && valid.running()) << cmd.err() << leds.err() << valid.err();
      const auto [joints, led] = hal_counts();
      EXPECT_EQ(joints, 0) << "hal_nao counted the intruder's joint commands";
      EXPECT_EQ(led, 0) << "hal_nao counted the intruder's LED commands";
      const auto now = joint_positions();
      ASSERT_EQ(now.size(), 25u);
      for (size_t j : kCommandedJoints) EXPECT_NEAR(now[j], rest[j], 0.05) << "joint " << j << " moved";
    }
  }

  std::string hal_status_text()
  {
    auto echo = on_robot({"echo", "nao/hal_status", "--count", "1", "--timeout", "10"});
    echo->wait(15s);
    return echo->out();
  }

  // The robot's own command (its identity, robot-local) does reach hal_nao and moves the joints:
  // the observation above can see a command.
  void robots_own_command_moves_joints()
  {
    const auto rest = joint_positions();
    ASSERT_EQ(rest.size(), 25u);
    auto env = robot_env_;
    const bool secured = robot_env_.count("NAOSTACK_SECURITY_DIR") > 0;
    env["CYCLONEDDS_URI"] =
        cyclone_config(tmp_ / "cyc-robot.xml", "lo", "127.0.0.1",
                       secured ? fs::path(robot_env_.at("NAOSTACK_SECURITY_DIR")) : fs::path(), robot_name_);
    std::vector<double> now;
    auto moves = [&](std::chrono::milliseconds within) {
      return test::wait_until(
          [&] {
            now = joint_positions();
            if (now.size() != 25) return false;
            return std::abs(now[2] - (rest[2] + 0.8)) < 0.1;
          },
          within);
    };
    auto cmd = std::make_unique<Process>(in(robot_, shoulder_command(rest[2] + 0.8)), env);
    bool moved = moves(30s);
    for (int again = 0; again < 3 && !moved &&
                        cmd->err().find("Failed to convert octet sequence to ASN1 integer") != std::string::npos;
         ++again) {
      // Cyclone 0.10.2 and Fast DDS 2.9 sometimes fail the DH handshake for a participant's key
      // ("Begin handshake reply failed ... ASN1 integer", seen in CI before and after issue 18,
      // both libraries' own bug; once a new peer failed too): a new participant has a new key.
      // Said, and tried up to three more times.
      std::cout << "secure_deploy: the Cyclone peer's handshake failed (ASN1), a new peer\n";
      cmd = std::make_unique<Process>(in(robot_, shoulder_command(rest[2] + 0.8)), env);
      moved = moves(30s);
    }
    Process& cmdr = *cmd;
    EXPECT_TRUE(moved) << "the robot's own joint command did not move LShoulderPitch to " << rest[2] + 0.8 << ": "
                       << (now.size() == 25 ? now[2] : -1) << "\n"
                       << cmdr.err();
    EXPECT_GT(hal_counts().first, 0) << "hal_nao counted none of the robot's own commands";
  }

  // 30 s of fake participants from the intruder at the robot's ports: no LoLA reply missed, the
  // robot's processes grow less than the bound.
  void flood_is_bounded()
  {
    const auto before = hal_frames();
    ASSERT_GE(before.first, 0);
    ASSERT_GE(before.second, 0);
    long rss0 = 0;
    const auto procs0 = rss_under(prefix_);
    for (const auto& [pid, kb] : procs0) rss0 += kb;
    ASSERT_GE(procs0.size(), 9u) << "the robot stack's processes (launcher + 8) were not found";
    Process flood(in(intruder_,
                     {"/usr/bin/python3",
                      std::string(std::getenv("NAOSTACK_CONFIG_DIR")) + "/../test/interop/netns/spdp_flood.py",
                      "--target", robot_.ip, "--domain", std::to_string(domain_), "--ids", "16", "--seconds", "30",
                      "--rate", "1000", "--locator", intruder_.ip}),
                  {});
    // Halfway: by now far more fake participants than the profile's 128 have arrived; from here on
    // a bounded process does not grow with them.
    std::this_thread::sleep_for(15s);
    std::map<pid_t, std::string> names;
    const auto half = rss_under(prefix_, &names);
    ASSERT_EQ(flood.wait(60s), 0) << flood.err();
    std::cout << "flood: " << flood.out();
    // Far beyond the profile's 128 (how many this machine sends in 30 s depends on its load).
    EXPECT_GE(last_number(flood.out(), "participants"), 1000) << "the flood did not flood";
    long rss1 = 0;
    const auto procs1 = rss_under(prefix_);
    for (const auto& [pid, kb] : procs1) rss1 += kb;
    std::cout << "robot processes: " << procs0.size() << " -> " << procs1.size() << ", resident " << rss0 / 1024
              << " -> " << rss1 / 1024 << " MB" << std::endl;
    EXPECT_EQ(procs1.size(), procs0.size()) << "a robot process died or restarted during the flood";
    EXPECT_LT(rss1 - rss0, 64 * 1024) << "robot memory grew by " << (rss1 - rss0) / 1024 << " MB during the flood";
    // Per process over the second half, per fake participant sent then (the rate is constant):
    // unbounded, each team-facing process keeps a proxy per fake participant (measured with the
    // limits removed: about 500 B each); bounded, 0-300 B each were seen (Fast DDS bookkeeping the
    // limits do not cover, and noise: robot-local processes, which the flood cannot reach, grew
    // up to 140 B "per fake participant" in the same window; docs/deploy.md). The margin is thin.
    // The logger is left out: its log buffer fills by design.
    const double second_half = std::max<long long>(last_number(flood.out(), "participants"), 2) / 2.0;
    for (const auto& [pid, kb] : procs1) {
      if (!half.count(pid) || names[pid].find(" logger") != std::string::npos) continue;
      const double per = (kb - half.at(pid)) * 1024.0 / second_half;
      std::cout << "  " << names[pid].substr(names[pid].rfind(' ') + 1) << ": " << per
                << " B per fake participant in the second half\n";
      EXPECT_LT(per, 400) << names[pid] << " grew with the fake participants";
    }
    const auto after = hal_frames();
    EXPECT_GT(after.first, before.first) << "hal_nao answered no frame during the flood";
    EXPECT_EQ(after.second, before.second) << "hal_nao missed LoLA replies during the flood";
    // The launcher says "restart 1 in ..." for every crash it restarts.
    EXPECT_EQ(stack_->out().find("restart 1 in"), std::string::npos) << stack_->out();
  }

  test::TempDir tmp_{"naostack-secdeploy"};
  std::unique_ptr<test::Lan> lan_;
  std::string socket_;
  Host robot_, laptop_, intruder_;
  int domain_ = 0;
  const std::string robot_name_ = "sec1";
  fs::path bin_, home_, prefix_, team_dir_;
  std::map<std::string, std::string> robot_env_;
  std::string deploy_log_;
  std::unique_ptr<Process> sim_, stack_;
};

}  // namespace

TEST_F(SecureDeploy, DeployedRobotIsMovedByNoIntruderAndTheLaptopStillSeesIt)
{
  deploy(false);
  // Deploy made the team's material and installed the robot's own identity, owner-only.
  const fs::path sec = prefix_ / "share/naostack/security";
  ASSERT_EQ(robot_env_["NAOSTACK_SECURITY_DIR"], sec.string()) << deploy_log_;
  EXPECT_EQ(robot_env_.count("NAOSTACK_INSECURE"), 0u);
  EXPECT_EQ(fs::status(sec).permissions() & fs::perms::all, fs::perms::owner_all);
  for (const char* f : {"ca.pem", "governance.p7s", "sec1.pem", "sec1_key.pem", "sec1_permissions.p7s"}) {
    ASSERT_TRUE(fs::exists(sec / f)) << f;
    EXPECT_EQ(fs::status(sec / f).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write) << f;
  }
  EXPECT_FALSE(fs::exists(sec / "ca_key.pem")) << "the CA's key went to the robot";
  EXPECT_FALSE(fs::exists(sec / "laptop_key.pem")) << "the laptop's key went to the robot";
  EXPECT_TRUE(fs::exists(team_dir_ / "laptop.pem"));
  start_robot();
  EXPECT_EQ(stack_->out().find("WARNING: DDS Security is off"), std::string::npos) << stack_->out();

  // The laptop, with the identity deploy made for it, sees health, thumbnails and perception.
  const auto topic = test::bin("naostack-topic");
  const auto le = laptop_env(true);
  Process health(in(laptop_, {topic, "echo", "team/health", "--all-robots", "--count", "2", "--timeout", "40",
                              "--profile", "robot"}),
                 le);
  Process thumbs(in(laptop_, {topic, "echo", "nao/thumbnail", "--all-robots", "--count", "2", "--timeout", "120",
                              "--profile", "robot"}),
                 le);
  Process boundary(in(laptop_, {topic, "echo", "nao/field_boundary", "--all-robots", "--count", "2", "--timeout", "40",
                                "--profile", "robot"}),
                   le);
  Process obstacles(in(laptop_, {topic, "echo", "nao/us_obstacles", "--all-robots", "--count", "2", "--timeout", "40",
                                 "--profile", "robot"}),
                    le);
  EXPECT_EQ(health.wait(45s), 0) << "the laptop got no team/health: " << health.err();
  EXPECT_NE(health.out().find("\"robot_name\":\"sec1\""), std::string::npos) << health.out().substr(0, 400);
  EXPECT_NE(health.out().find("\"insecure\":false"), std::string::npos) << health.out().substr(0, 400);
  EXPECT_EQ(thumbs.wait(125s), 0) << "the laptop got no thumbnails: " << thumbs.err();
  EXPECT_EQ(boundary.wait(45s), 0) << "the laptop got no field boundary: " << boundary.err();
  EXPECT_EQ(obstacles.wait(45s), 0) << "the laptop got no ultrasound obstacles: " << obstacles.err();
  // The robot's hardware topics stay on the robot.
  Process sensors(in(laptop_, {topic, "echo", "nao/sensors", "--all-robots", "--timeout", "8", "--profile", "robot"}),
                  le);
  EXPECT_EQ(sensors.wait(15s), 1) << "nao/sensors reached the laptop:\n" << sensors.out().substr(0, 300);

  // preflight on the laptop picks up the laptop's identity and hears the robot: not insecure.
  Process pre(in(laptop_, {(bin_ / "naostack").string(), "preflight", "--robots",
                           (tmp_ / "config/robots.yaml").string(), "--target-dir", (tmp_ / "target").string(),
                           "--config-dir", (tmp_ / "config").string(), "--profile", "robot"}),
              laptop_env(false), {.merge_stderr = true});
  pre.wait(60s);
  EXPECT_EQ(pre.out().find("no team/health"), std::string::npos) << pre.out();
  EXPECT_EQ(pre.out().find("DDS Security"), std::string::npos) << pre.out();

  intruder_moves_nothing(true);
  robots_own_command_moves_joints();
}

TEST_F(SecureDeploy, DiscoveryFloodMissesNoLolaReplyAndMemoryStaysBounded)
{
  deploy(false);
  start_robot();
  // The stack has settled (hal_nao answering, everyone discovered) before the flood, and the
  // team's laptop is watching health, as during a game.
  ASSERT_TRUE(test::wait_until([&] { return hal_frames().first > 200; }, 30s));
  Process health(in(laptop_, {test::bin("naostack-topic"), "echo", "team/health", "--all-robots", "--timeout", "300",
                              "--profile", "robot"}),
                 laptop_env(true));
  ASSERT_GE(health.wait_for("\"robot_name\":\"sec1\"", 60s), 0) << "the laptop got no team/health before the flood";
  flood_is_bounded();
  // Still the team's: the laptop that was there keeps receiving health after the flood. (A
  // participant that joins while the flood's fake participants fill the table is not discovered
  // until their lease ends: docs/deploy.md.)
  const size_t after_flood = health.line_count();
  EXPECT_GE(health.wait_for("\"robot_name\":\"sec1\"", 30s, after_flood), 0)
      << "the laptop's health stopped with the flood";
}

TEST_F(SecureDeploy, InsecureDeployWarnsIsNoGoAndStillKeepsTheActuatorsLocal)
{
  deploy(true);
  EXPECT_EQ(robot_env_.count("NAOSTACK_SECURITY_DIR"), 0u);
  EXPECT_EQ(robot_env_["NAOSTACK_INSECURE"], "1");
  EXPECT_FALSE(fs::exists(prefix_ / "share/naostack/security"));
  EXPECT_NE(test::read_file(prefix_ / "manifest.yaml").find("security: insecure"), std::string::npos);
  EXPECT_NE(deploy_log_.find("WARNING: --insecure"), std::string::npos) << deploy_log_;
  start_robot();
  // Every start warns: the launcher, and each process.
  EXPECT_NE(stack_->out().find("naostack: WARNING: DDS Security is off (deployed --insecure)"), std::string::npos)
      << stack_->out();
  EXPECT_TRUE(test::wait_until(
      [&] { return stack_->out().find("[health] [naostack] WARNING: DDS Security is off") != std::string::npos; }, 5s))
      << stack_->out();

  // The laptop's monitor (no security, as the lab's laptop) shows the robot as insecure.
  const int port = test::free_port();
  Process monitor(in(laptop_, {test::bin("naostack-monitor"), "--profile", "robot", "--peer", robot_.ip, "--port",
                               std::to_string(port)}),
                  laptop_env(false));
  std::string state;
  const bool shown = test::wait_until(
      [&] {
        Process get(in(laptop_, {"/usr/bin/python3", "-c",
                                 "import urllib.request;print(urllib.request.urlopen('http://127.0.0.1:" +
                                     std::to_string(port) + "/api/state',timeout=2).read().decode())"}),
                    {});
        get.wait(5s);
        state = get.out();
        return state.find("\"insecure\":true") != std::string::npos;
      },
      40s);
  EXPECT_TRUE(shown) << "monitor state: " << state.substr(0, 1500);
  EXPECT_NE(state.find("\"insecure\""), std::string::npos);
  {
    Process text(in(laptop_, {"/usr/bin/python3", "-c",
                              "import urllib.request;print(urllib.request.urlopen('http://127.0.0.1:" +
                                  std::to_string(port) + "/api/state',timeout=2).read().decode())"}),
                 {});
    text.wait(5s);
    std::smatch m;
    const std::string s = text.out();
    EXPECT_TRUE(std::regex_search(s, m, std::regex("\"warning_names\":\\[[^\\]]*\"insecure\""))) << s.substr(0, 1500);
  }

  // preflight on the laptop: no-go, from health and from the manifest.
  Process pre(in(laptop_, {(bin_ / "naostack").string(), "preflight", "--robots",
                           (tmp_ / "config/robots.yaml").string(), "--target-dir", (tmp_ / "target").string(),
                           "--config-dir", (tmp_ / "config").string(), "--profile", "robot"}),
              laptop_env(false), {.merge_stderr = true});
  EXPECT_EQ(pre.wait(60s), 1) << pre.out();
  EXPECT_NE(pre.out().find("sec1        NO-GO"), std::string::npos) << pre.out();
  EXPECT_NE(pre.out().find("no-go: runs without DDS Security"), std::string::npos) << pre.out();
  EXPECT_NE(pre.out().find("no-go: deployed with --insecure"), std::string::npos) << pre.out();

  // Without security the robot-local profile alone keeps hal_nao out of the intruder's reach.
  intruder_moves_nothing(false);
  flood_is_bounded();
}
