// `naostack deploy` into a local target directory (the robot side run for real: rsync, the
// install script, unit files with the prefix, identity overlay, manifest; systemctl replaced by a
// recorder), then `naostack preflight` against simulated robots publishing team/health in their
// own partitions: the robot with an old build and the one with a low battery are no-go. Deploy
// turns DDS Security on (the team's material under HOME, each robot its own identity); preflight
// listens with the laptop's identity, and the robot deployed --insecure is no-go for that.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "nao.h"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
namespace rt = naostack::runtime;
using naostack::test::Process;
using namespace std::chrono_literals;

namespace {

// A simulated robot: its own participant (partition = robot name) publishing RobotHealth.
class FakeRobot {
public:
  // security_dir: the team's material (identity `name`); empty: without DDS Security.
  FakeRobot(const std::string& name, int player, const std::string& version, float battery,
            const fs::path& security_dir = {})
  {
    rt::ParticipantOptions po;
    po.robot = name;
    po.name = "fake-" + name;
    po.security_dir = security_dir;
    po.security_identity = name;
    participant_ = std::make_unique<rt::Participant>(po);
    pub_ = std::make_unique<rt::Publication<nao::RobotHealth>>(*participant_, naostack::topics::health, "health",
                                                               counter_);
    msg_.robot_name(name);
    msg_.player_number(static_cast<uint8_t>(player));
    msg_.team_number(5);
    msg_.battery_charge(battery);
    for (auto& t : msg_.joint_temperature_c()) t = 38.f;
    msg_.software_version(version);
    msg_.config_hash("cfg");
    thread_ = std::thread([this] {
      while (!stop_) {
        msg_.header().stamp_ns(0);
        pub_->publish(msg_);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    });
  }
  ~FakeRobot()
  {
    stop_ = true;
    thread_.join();
    pub_.reset();
  }

private:
  std::unique_ptr<rt::Participant> participant_;
  rt::TopicCounter counter_;
  std::unique_ptr<rt::Publication<nao::RobotHealth>> pub_;
  nao::RobotHealth msg_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

TEST(DeployAndPreflight, DeploysToATargetDirAndPreflightNamesOldBuildAndLowBattery)
{
  const naostack::test::TempDir tmp_dir("naostack-deploy");
  const fs::path tmp = tmp_dir.path();
  const fs::path bin = fs::path(naostack::test::bin("naostack")).parent_path();
  const std::string domain = std::to_string(naostack::test::domain());

  Process ver({(bin / "naostack").string(), "version"});
  ASSERT_EQ(ver.wait(5s), 0) << ver.err();
  std::string version = ver.out();
  version.erase(version.find_last_not_of("\n") + 1);
  ASSERT_FALSE(version.empty());

  // The team: three robots, this build played a test game.
  std::ofstream(tmp / "robots.yaml") << "team_number: 5\ndomain: " << domain
                                     << "\nnetwork: {subnet: 10.0.5.0/24, install: systemd}\n"
                                        "played_builds: played.yaml\n"
                                        "preflight: {health_wait_s: 2.5, min_battery_charge: 0.5}\n"
                                        "robots:\n"
                                        "  - {name: pf1, address: 10.0.5.11, player: 1}\n"
                                        "  - {name: pf2, address: 10.0.5.12, player: 2}\n"
                                        "  - {name: pf3, address: 10.0.5.13, player: 3}\n"
                                        "  - {name: pf4, address: 10.0.5.14, player: 4}\n";
  {
    Process played({(bin / "naostack").string(), "played", version, "--robots", (tmp / "robots.yaml").string(),
                    "--note", "test kickoff"},
                   {}, {.merge_stderr = true});
    ASSERT_EQ(played.wait(5s), 0) << played.out();
  }

  // Deploy: real rsync and install script into tmp/target/<robot>; systemctl records its calls.
  std::ofstream(tmp / "systemctl") << "#!/bin/sh\necho \"$@\" >> " << (tmp / "systemctl.log").string() << "\n";
  fs::permissions(tmp / "systemctl", fs::perms::owner_all);
  const std::map<std::string, std::string> deploy_env{{"NAOSTACK_SYSTEMCTL", (tmp / "systemctl").string()},
                                                      {"HOME", tmp.string()}};
  Process deploy({(bin / "naostack").string(), "deploy", "--no-build", "--build-dir", bin.parent_path().string(),
                  "--robots", (tmp / "robots.yaml").string(), "--target-dir", (tmp / "target").string(), "pf1", "pf2",
                  "pf3"},
                 deploy_env, {.merge_stderr = true});
  ASSERT_EQ(deploy.wait(120s), 0) << deploy.out();
  // pf4 for a lab without certificates.
  Process insecure({(bin / "naostack").string(), "deploy", "--no-build", "--build-dir", bin.parent_path().string(),
                    "--robots", (tmp / "robots.yaml").string(), "--target-dir", (tmp / "target").string(), "--insecure",
                    "pf4"},
                   deploy_env, {.merge_stderr = true});
  ASSERT_EQ(insecure.wait(120s), 0) << insecure.out();
  const fs::path team_security = tmp / ".config/naostack/team5-security";
  EXPECT_TRUE(fs::exists(team_security / "ca_key.pem")) << deploy.out();
  for (const char* r : {"pf1", "pf2", "pf3", "pf4"}) {
    EXPECT_TRUE(fs::exists(team_security / (std::string(r) + "_key.pem"))) << "every robot of the file has an identity";
  }
  // A second deploy reuses the team's CA and the robots' identities.
  const auto ca_before = naostack::test::read_file(team_security / "ca.pem");
  const auto key_before = naostack::test::read_file(team_security / "pf1_key.pem");
  {
    Process again({(bin / "naostack").string(), "deploy", "--no-build", "--no-restart", "--build-dir",
                   bin.parent_path().string(), "--robots", (tmp / "robots.yaml").string(), "--target-dir",
                   (tmp / "target").string(), "pf1"},
                  deploy_env, {.merge_stderr = true});
    ASSERT_EQ(again.wait(120s), 0) << again.out();
  }
  EXPECT_EQ(naostack::test::read_file(team_security / "ca.pem"), ca_before);
  EXPECT_EQ(naostack::test::read_file(team_security / "pf1_key.pem"), key_before);
  EXPECT_EQ(naostack::test::read_file(tmp / "target/pf1/share/naostack/security/pf1_key.pem"), key_before);
  for (const char* r : {"pf1", "pf2", "pf3", "pf4"}) {
    const fs::path root = tmp / "target" / r;
    EXPECT_TRUE(fs::exists(root / "bin" / "naostack-node")) << r;
    EXPECT_TRUE(fs::exists(root / "share/naostack/config/qos/naostack.xml")) << r;
    const auto manifest = naostack::test::read_file(root / "manifest.yaml");
    EXPECT_NE(manifest.find("robot: " + std::string(r)), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("version: \"" + version + "\""), std::string::npos) << manifest;
    // The identity node's overlay: the one place every node takes the numbers from.
    const auto id = naostack::test::read_file(root / "share/naostack/identity/identity.yaml");
    EXPECT_NE(id.find("team_number: 5"), std::string::npos);
    EXPECT_NE(id.find(std::string("player_number: ") + r[2]), std::string::npos) << id;
    EXPECT_NE(id.find(std::string("goalkeeper: ") + (r[2] == '1' ? "true" : "false")), std::string::npos) << id;
    EXPECT_NE(id.find("kept_file: \"" + root.string() + "/var/identity-kept.yaml\""), std::string::npos) << id;
    EXPECT_FALSE(fs::exists(root / "share/naostack/identity/gamecontroller.yaml")) << "no node keeps the numbers";
    const auto renv = naostack::test::read_file(root / "share/naostack/identity/robot.env");
    EXPECT_NE(renv.find(std::string("NAOSTACK_ROBOT=") + r), std::string::npos);
    EXPECT_NE(renv.find("NAOSTACK_DOMAIN=" + domain), std::string::npos);
    const bool lab = std::string(r) == "pf4";
    EXPECT_EQ(renv.find("NAOSTACK_SECURITY_DIR=" + (root / "share/naostack/security").string()) != std::string::npos,
              !lab)
        << renv;
    EXPECT_EQ(renv.find("NAOSTACK_INSECURE=1") != std::string::npos, lab) << renv;
    EXPECT_NE(manifest.find(lab ? "security: insecure" : "security: dds-security"), std::string::npos) << manifest;
  }
  // Units went to the user unit folder with the robot's prefix; the service was restarted.
  const auto unit = naostack::test::read_file(tmp / ".config/systemd/user/naostack.service");
  // The last deploy (pf1 again) wrote them last; each process's profile comes from the stack file.
  EXPECT_NE(unit.find("ExecStart=" + (tmp / "target" / "pf1").string() + "/bin/naostack run ${NAOSTACK_STACK}"),
            std::string::npos)
      << unit;
  const auto calls = naostack::test::read_file(tmp / "systemctl.log");
  size_t restarts = 0;
  for (size_t p = calls.find("--user restart naostack.service"); p != std::string::npos;
       p = calls.find("--user restart naostack.service", p + 1))
    ++restarts;
  EXPECT_EQ(restarts, 4u) << calls;

  // Preflight against three simulated robots: pf2 runs an old build, pf3 has a low battery.
  // pf1-3 with their identities, pf4 (deployed --insecure) without security.
  FakeRobot r1("pf1", 1, version, 0.9f, team_security);
  FakeRobot r2("pf2", 2, "0ldbuild0000", 0.9f, team_security);
  FakeRobot r3("pf3", 3, version, 0.2f, team_security);
  FakeRobot r4("pf4", 4, version, 0.9f);
  // The laptop's identity is picked up from where deploy made it (HOME).
  Process pre({(bin / "naostack").string(), "preflight", "--robots", (tmp / "robots.yaml").string(), "--target-dir",
               (tmp / "target").string()},
              {{"HOME", tmp.string()}}, {.merge_stderr = true});
  const int ps = pre.wait(30s);
  const auto out = pre.out();
  EXPECT_EQ(ps, 1) << out;
  std::cout << out;
  auto verdict_line = [&out](const std::string& robot) {
    const auto p = out.find("\n" + robot + " ");
    return p == std::string::npos ? std::string() : out.substr(p + 1, out.find('\n', p + 1) - p - 1);
  };
  EXPECT_NE(verdict_line("pf1").find("GO"), std::string::npos) << out;
  EXPECT_EQ(verdict_line("pf1").find("NO-GO"), std::string::npos) << out;
  EXPECT_NE(verdict_line("pf2").find("NO-GO"), std::string::npos) << out;
  EXPECT_NE(verdict_line("pf3").find("NO-GO"), std::string::npos) << out;
  EXPECT_NE(out.find("no-go: build 0ldbuild0000 never played"), std::string::npos) << out;
  EXPECT_NE(out.find("no-go: runs build 0ldbuild0000 but " + version + " was deployed"), std::string::npos) << out;
  EXPECT_NE(out.find("no-go: battery 20 % < 50 %"), std::string::npos) << out;
  EXPECT_NE(verdict_line("pf4").find("NO-GO"), std::string::npos) << out;
  EXPECT_NE(out.find("no-go: runs without DDS Security"), std::string::npos) << out;
  EXPECT_NE(out.find("no-go: deployed with --insecure"), std::string::npos) << out;
  EXPECT_EQ(out.find("no team/health"), std::string::npos) << "preflight did not hear a robot:\n" << out;
  EXPECT_NE(out.find("1 of 4 robots go"), std::string::npos) << out;
}
