// The deploy plan: what is copied where and which commands run, for ssh robots (not run here)
// and for a local target directory (run in test/integration/deploy).
#include <gtest/gtest.h>

#include "deploy/robot_deploy.hpp"

using namespace naostack::deploy;

namespace {
const char* kRobots = R"(
team_number: 7
domain: 4
network: {subnet: 10.0.7.0/24, ssh_user: nao, prefix: /home/nao/ns, install: systemd}
robots:
  - {name: r1, address: 10.0.7.11, player: 1}
  - {name: r2, address: 10.0.7.12, player: 2}
  - {name: r3, address: 10.0.7.13, player: 3}
)";

DeployOptions options()
{
  DeployOptions o;
  o.source_dir = "/src";
  o.config_dir = "/nonexistent-config";
  o.build_dir = "/b";
  o.version = "abc";
  return o;
}
}  // namespace

TEST(DeployPlan, SshRobotGetsRsyncAndRemoteInstallWithItsIdentity)
{
  const auto rf = parse_robots(kRobots, "/cfg/robots.yaml");
  auto o = options();
  o.robots = {"r2"};
  const auto plans = plan_deploy(rf, o);
  ASSERT_EQ(plans.size(), 1u);
  const auto& p = plans[0];
  EXPECT_EQ(p.stage, std::filesystem::path("/b/deploy-stage/r2"));
  EXPECT_EQ(p.destination, "nao@10.0.7.12:/home/nao/ns/");
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_EQ(shell_quote(p.steps[0].argv),
            "rsync -az --delete -e 'ssh -o ConnectTimeout=5 -o BatchMode=yes' --rsync-path 'mkdir -p /home/nao/ns && "
            "rsync' /b/deploy-stage/r2/ "
            "nao@10.0.7.12:/home/nao/ns/");
  EXPECT_EQ(shell_quote(p.steps[1].argv),
            "ssh -o ConnectTimeout=5 -o BatchMode=yes nao@10.0.7.12 "
            "'sh /home/nao/ns/share/naostack/deploy/robot-install.sh /home/nao/ns'");
  EXPECT_EQ(p.env.at("NAOSTACK_ROBOT"), "r2");
  EXPECT_EQ(p.env.at("NAOSTACK_PLAYER"), "2");
  EXPECT_EQ(p.env.at("NAOSTACK_TEAM"), "7");
  EXPECT_EQ(p.env.at("NAOSTACK_DOMAIN"), "4");
  EXPECT_EQ(p.env.at("NAOSTACK_PEERS"), "10.0.7.11,10.0.7.13");
  EXPECT_EQ(p.env.at("NAOSTACK_INSTALL"), "systemd");
  EXPECT_EQ(p.manifest.player, 2);
  EXPECT_EQ(p.manifest.team, 7);
  EXPECT_EQ(p.manifest.version, "abc");
  EXPECT_EQ(p.manifest.calibration_hash, "none");
}

TEST(DeployPlan, NoRestartReachesTheInstallScript)
{
  const auto rf = parse_robots(kRobots, "/cfg/robots.yaml");
  auto o = options();
  o.restart = false;
  const auto plans = plan_deploy(rf, o);
  ASSERT_EQ(plans.size(), 3u);
  EXPECT_EQ(plans[0].steps[1].argv.back().rfind("NAOSTACK_NO_RESTART=1 sh ", 0), 0u);
  o.target_dir = "/t";
  const auto local = plan_deploy(rf, o);
  EXPECT_EQ(local[0].prefix, "/t/r1");
  EXPECT_EQ(shell_quote(local[0].steps[0].argv), "rsync -a --delete /b/deploy-stage/r1/ /t/r1/");
  EXPECT_EQ(local[0].steps[1].env.at("NAOSTACK_NO_RESTART"), "1");
}

TEST(DeployPlan, UnknownRobotIsAnError)
{
  const auto rf = parse_robots(kRobots, "/cfg/robots.yaml");
  auto o = options();
  o.robots = {"r9"};
  EXPECT_THROW(plan_deploy(rf, o), RobotsError);
}

TEST(DeployPlan, BuildStepBuildsTheRobotBinaries)
{
  EXPECT_EQ(shell_quote(build_step(options()).argv), "cmake --build /b -j2 --target naostack naostack-node");
}

TEST(ShellQuote, QuotesWhatTheShellWouldSplit)
{
  EXPECT_EQ(shell_quote({"a", "b c", "it's"}), "a 'b c' 'it'\\''s'");
  EXPECT_EQ(shell_quote({""}), "''");
}
