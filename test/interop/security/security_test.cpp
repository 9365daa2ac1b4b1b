// DDS Security for what crosses the network (builtin PKI-DH, Access-Permissions, AES-GCM-GMAC),
// with a team's material made by scripts/make-team-certs.sh: members interoperate (Fast DDS and
// Cyclone DDS), a participant without the team's certificate (none, or another CA's) can neither
// read team/health nor publish a joint command; within the team, the permissions let only the
// robot itself write its actuator topics (issue 23): not the laptop, not another robot.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::TempDir;

namespace {

class Security : public ::testing::Test {
protected:
  static void SetUpTestSuite()
  {
    dir_ = new TempDir("naostack-pki");
    const std::string script = std::string(std::getenv("NAOSTACK_CONFIG_DIR")) + "/../scripts/make-team-certs.sh";
    ASSERT_EQ(std::system(("bash " + script + " --laptop laptop " + (*dir_ / "team").string() +
                           " team7 nao1 nao2 cyclone >/dev/null")
                              .c_str()),
              0);
    ASSERT_EQ(std::system(("bash " + script + " " + (*dir_ / "rogue").string() + " rogue intruder >/dev/null").c_str()),
              0);
  }
  static void TearDownTestSuite()
  {
    delete dir_;
    dir_ = nullptr;
  }

  std::map<std::string, std::string> env(int offset, const std::string& identity, const std::string& pki = "team")
  {
    const char* d = std::getenv("NAOSTACK_DOMAIN");
    std::map<std::string, std::string> e{{"NAOSTACK_DOMAIN", std::to_string((d ? std::atoi(d) : 196) + offset)},
                                         {"NAOSTACK_ROBOT", "nao1"}};
    if (!identity.empty()) {
      e["NAOSTACK_SECURITY_DIR"] = (*dir_ / pki).string();
      e["NAOSTACK_SECURITY_IDENTITY"] = identity;
    }
    return e;
  }

  // Cyclone: the loopback configuration plus the Security section for `identity`.
  std::string cyclone_config(const std::string& identity)
  {
    const std::string lib = "/usr/lib/x86_64-linux-gnu/libddsc0debian/";
    const auto f = [&](const std::string& name) { return "file:" + (*dir_ / "team" / name).string(); };
    std::string xml = test::read_file(std::string(std::getenv("NAOSTACK_CONFIG_DIR")) + "/qos/cyclone-loopback.xml");
    const std::string security =
        "    <Security>\n"
        "      <Authentication>\n"
        "        <Library path=\"" +
        lib +
        "libdds_security_auth.so\" initFunction=\"init_authentication\" "
        "finalizeFunction=\"finalize_authentication\"/>\n"
        "        <IdentityCA>" +
        f("ca.pem") +
        "</IdentityCA>\n"
        "        <IdentityCertificate>" +
        f(identity + ".pem") +
        "</IdentityCertificate>\n"
        "        <PrivateKey>" +
        f(identity + "_key.pem") +
        "</PrivateKey>\n"
        "      </Authentication>\n"
        "      <AccessControl>\n"
        "        <Library path=\"" +
        lib +
        "libdds_security_ac.so\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>\n"
        "        <Governance>" +
        f("governance.p7s") +
        "</Governance>\n"
        "        <PermissionsCA>" +
        f("ca.pem") +
        "</PermissionsCA>\n"
        "        <Permissions>" +
        f(identity + "_permissions.p7s") +
        "</Permissions>\n"
        "      </AccessControl>\n"
        "      <Cryptographic>\n"
        "        <Library path=\"" +
        lib +
        "libdds_security_crypto.so\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/>\n"
        "      </Cryptographic>\n"
        "    </Security>\n";
    xml.replace(xml.find("  </Domain>"), 0, security);
    const auto path = *dir_ / ("cyclone-" + identity + ".xml");
    std::ofstream(path) << xml;
    return "file://" + path.string();
  }

  static TempDir* dir_;
};
TempDir* Security::dir_ = nullptr;

std::vector<std::string> topic_cmd(std::vector<std::string> args)
{
  args.insert(args.begin(), test::bin("naostack-topic"));
  return args;
}

}  // namespace

TEST_F(Security, OnlyTeamMembersReadTeamHealth)
{
  Process pub(topic_cmd({"pub", "team/health", "--rate", "10"}), env(0, "nao1"));
  Process member(topic_cmd({"echo", "team/health", "--all-robots", "--count", "3", "--timeout", "30"}),
                 env(0, "laptop"));
  Process plain(topic_cmd({"echo", "team/health", "--all-robots", "--timeout", "10"}), env(0, ""));
  Process rogue(topic_cmd({"echo", "team/health", "--all-robots", "--timeout", "10"}), env(0, "intruder", "rogue"));
  EXPECT_EQ(member.wait(35s), 0) << "the team's laptop read nothing: " << member.err();
  EXPECT_NE(member.out().find("\"robot_name\""), std::string::npos);
  EXPECT_EQ(plain.wait(20s), 1) << "a participant without security read team/health:\n" << plain.out().substr(0, 300);
  EXPECT_TRUE(plain.out().empty());
  EXPECT_EQ(rogue.wait(20s), 1) << "a participant with another CA's certificate read team/health";
  EXPECT_TRUE(rogue.out().empty());
}

TEST_F(Security, OnlyTeamMembersPublishJointCommands)
{
  // The robot's side listens for joint commands, secured.
  Process robot(topic_cmd({"echo", "nao/joint_command", "--timeout", "12"}), env(1, "nao1"));
  Process plain(topic_cmd({"pub", "nao/joint_command", "--rate", "20"}), env(1, ""));
  Process rogue(topic_cmd({"pub", "nao/joint_command", "--rate", "20"}), env(1, "intruder", "rogue"));
  EXPECT_EQ(robot.wait(20s), 1) << "an unauthorised writer's joint command arrived:\n" << robot.out().substr(0, 300);
  EXPECT_TRUE(robot.out().empty());
  // The same reader setup does receive the robot's own commands (its motion process).
  Process robot2(topic_cmd({"echo", "nao/joint_command", "--count", "3", "--timeout", "30"}), env(1, "nao1"));
  Process own(topic_cmd({"pub", "nao/joint_command", "--rate", "20"}), env(1, "nao1"));
  EXPECT_EQ(robot2.wait(35s), 0) << robot2.err();
  EXPECT_NE(robot2.out().find("\"position_rad\""), std::string::npos);
}

TEST_F(Security, OnlyTheLaptopRequestsAnIdentityChange)
{
  // nao1's identity node reads team/identity_request of every partition (naostack replace).
  Process robot(topic_cmd({"echo", "team/identity_request", "--all-robots", "--timeout", "12"}), env(1, "nao1"));
  Process other(topic_cmd({"pub", "team/identity_request", "--rate", "20"}), env(1, "nao2"));
  EXPECT_EQ(robot.wait(20s), 1) << "another robot's identity request arrived:\n" << robot.out().substr(0, 300);
  EXPECT_TRUE(robot.out().empty());
  Process robot2(topic_cmd({"echo", "team/identity_request", "--all-robots", "--count", "3", "--timeout", "30"}),
                 env(1, "nao1"));
  Process laptop(topic_cmd({"pub", "team/identity_request", "--rate", "20"}), env(1, "laptop"));
  EXPECT_EQ(robot2.wait(35s), 0) << "the laptop's identity request did not arrive: " << robot2.err();
  EXPECT_NE(robot2.out().find("\"player_number\""), std::string::npos);
}

TEST_F(Security, NeitherTheLaptopNorAnotherRobotWritesARobotsActuatorTopics)
{
  // Team members, authenticated, but their permissions grant no write of nao1's commands.
  Process robot(topic_cmd({"echo", "nao/joint_command", "--timeout", "15"}), env(3, "nao1"));
  Process leds(topic_cmd({"echo", "nao/leds", "--timeout", "15"}), env(3, "nao1"));
  Process laptop(topic_cmd({"pub", "nao/joint_command", "--rate", "20"}), env(3, "laptop"));
  Process laptop_leds(topic_cmd({"pub", "nao/leds", "--rate", "20"}), env(3, "laptop"));
  Process other(topic_cmd({"pub", "nao/joint_command", "--rate", "20"}), env(3, "nao2"));
  // ... while the laptop still reads what the robot publishes (team/health).
  Process pub(topic_cmd({"pub", "team/health", "--rate", "10"}), env(3, "nao1"));
  Process member(topic_cmd({"echo", "team/health", "--all-robots", "--count", "3", "--timeout", "30"}),
                 env(3, "laptop"));
  EXPECT_EQ(robot.wait(25s), 1) << "a team member's joint command reached nao1:\n" << robot.out().substr(0, 300);
  EXPECT_TRUE(robot.out().empty());
  EXPECT_EQ(leds.wait(25s), 1) << "the laptop's LED command reached nao1:\n" << leds.out().substr(0, 300);
  EXPECT_TRUE(leds.out().empty());
  EXPECT_EQ(member.wait(35s), 0) << "the laptop read no team/health: " << member.err();
}

TEST_F(Security, CycloneWithTeamCertificatesInteroperatesSecurely)
{
  auto cyc = env(2, "");
  cyc["CYCLONEDDS_URI"] = cyclone_config("cyclone");
  // Fast DDS (nao1) -> Cyclone (team member): content intact.
  Process pub(topic_cmd({"pub", "team/health", "--rate", "10", "--seed", "12"}), env(2, "nao1"));
  Process peer({test::bin("naostack-cyclone-peer"), "read", "--topics", "team/health", "--seed", "12", "--min", "3",
                "--timeout", "40"},
               cyc);
  EXPECT_EQ(peer.wait(45s), 0) << peer.out() << peer.err();
  // Cyclone -> Fast DDS (laptop).
  Process cwrite({test::bin("naostack-cyclone-peer"), "write", "--topics", "team/health", "--seed", "13", "--rate",
                  "10", "--duration", "40"},
                 cyc);
  Process reader(topic_cmd({"echo", "team/health", "--all-robots", "--count", "3", "--timeout", "40"}),
                 env(2, "laptop"));
  EXPECT_EQ(reader.wait(45s), 0) << "Fast DDS read nothing from the secured Cyclone writer: " << reader.err()
                                 << cwrite.err();
}
