// Issue 18 acceptance, through the real nodes: two robots deployed with `naostack deploy` (nao5
// as player 5, nao6 the substitute without a number) run their identity, gamecontroller,
// team_comm and health nodes under `naostack run`, with naostack-gc-sim as the GameController.
// Their health, preflight and GameController returns carry the deployed numbers; after
// `naostack replace nao6` all of them and the team messages carry the new one, and the command
// prints the time it took (under 5 s here).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "test/support/process.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using naostack::test::Process;
using naostack::test::TempDir;

namespace {

// The newest team/health line of `robot` (naostack-topic echo, compact JSON).
std::string health_of(const fs::path& bin, const std::string& robot)
{
  Process echo(
      {(bin / "naostack-topic").string(), "echo", "team/health", "--robot", robot, "--count", "1", "--timeout", "6"});
  echo.wait(10s);
  return echo.out();
}

int number(const std::string& json, const std::string& key)
{
  std::smatch m;
  return std::regex_search(json, m, std::regex("\"" + key + "\": ?([0-9]+)")) ? std::stoi(m[1]) : -1;
}

}  // namespace

TEST(Replace, ARunningSubstituteTakesTheNumberInSeconds)
{
  const fs::path bin = fs::path(naostack::test::bin("naostack")).parent_path();
  TempDir tmp("naostack-replace");
  const std::string domain = std::to_string(naostack::test::domain());
  const int base = 21000 + naostack::test::domain() * 10;  // this test's ports
  const fs::path config = tmp / "config";
  fs::copy(std::getenv("NAOSTACK_CONFIG_DIR"), config, fs::copy_options::recursive);
  // A stack of the nodes that carry the numbers; ports of this test, broadcast on loopback.
  std::ofstream(config / "stacks/team-test.yaml")
      << "stack: team-test\nprofile: loopback\nprocesses:\n"
         "  - name: team\n    nodes: [identity, gamecontroller, team_comm, health]\n"
         "    overlays: [\"${config}/../identity\", \"stacks/team-test-ports\"]\n";
  fs::create_directories(config / "stacks/team-test-ports");
  std::ofstream(config / "stacks/team-test-ports/gamecontroller.yaml")
      << "port: " << base << "\nreturn_port: " << base + 1 << "\nreturn_period_s: 0.5\n";
  std::ofstream(config / "stacks/team-test-ports/team_comm.yaml")
      << "port: " << base + 2 << "\nbroadcast_address: \"127.255.255.255\"\n";
  std::ofstream(config / "robots.yaml") << "team_number: 5\ndomain: " << domain
                                        << "\nstack: stacks/team-test.yaml\n"
                                           "network: {subnet: 127.0.0.0/8, install: systemd}\n"
                                           "played_builds: played.yaml\n"
                                           "robots:\n"
                                           "  - {name: nao5, address: 127.0.0.5, player: 5}\n"
                                           "  - {name: nao6, address: 127.0.0.6, player: 5, substitute: true}\n";
  std::ofstream(config / "played.yaml") << "[]\n";
  const std::string robots = (config / "robots.yaml").string();

  // Deployed as on an SD card (insecure: this test is about numbers, not certificates).
  std::ofstream(tmp / "systemctl") << "#!/bin/sh\nexit 0\n";
  fs::permissions(tmp / "systemctl", fs::perms::owner_all);
  Process deploy({(bin / "naostack").string(), "deploy", "--no-build", "--no-restart", "--insecure", "--build-dir",
                  bin.parent_path().string(), "--robots", robots, "--config-dir", config.string(), "--target-dir",
                  (tmp / "target").string()},
                 {{"NAOSTACK_SYSTEMCTL", (tmp / "systemctl").string()}, {"HOME", tmp.path().string()}},
                 {.merge_stderr = true});
  ASSERT_EQ(deploy.wait(180s), 0) << deploy.out();
  EXPECT_NE(naostack::test::read_file(tmp / "target/nao6/share/naostack/identity/identity.yaml")
                .find("player_number: 0"),
            std::string::npos)
      << "a substitute is deployed without a number";

  // The GameController, then each robot's deployed stack.
  Process gc({(bin / "naostack-gc-sim").string(), "--team", "5", "--players", "5", "--penalties-per-min", "0",
              "--half-s", "3000", "--port", std::to_string(base), "--return-port", std::to_string(base + 1),
              "--team-port", std::to_string(base + 2)});
  // A robot's deployed stack, as its naostack.service runs it.
  auto run_robot = [&](const std::string& r) {
    const fs::path root = tmp / "target" / r;
    return std::make_unique<Process>(
        std::vector<std::string>{(root / "bin/naostack").string(), "run",
                                 (root / "share/naostack/config/stacks/team-test.yaml").string(), "--robot", r,
                                 "--domain", domain, "--config-dir", (root / "share/naostack/config").string()},
        std::map<std::string, std::string>{{"NAOSTACK_INSECURE", "1"}}, naostack::test::Stdio{.merge_stderr = true});
  };
  auto preflight = [&] {
    Process pf({(bin / "naostack").string(), "preflight", "--robots", robots, "--target-dir", (tmp / "target").string(),
                "--wait", "2.5"},
               {}, {.merge_stderr = true});
    pf.wait(30s);
    return pf.out();
  };
  std::vector<std::unique_ptr<Process>> stacks;
  for (const char* r : {"nao5", "nao6"}) stacks.push_back(run_robot(r));
  for (auto& s : stacks) ASSERT_GE(s->wait_for("all ready", 30s), 0) << s->out();

  // Before: the deployed numbers in health and preflight.
  EXPECT_EQ(number(health_of(bin, "nao5"), "player_number"), 5);
  EXPECT_EQ(number(health_of(bin, "nao6"), "player_number"), 0);
  {
    const std::string pf = preflight();
    EXPECT_EQ(pf.find("reports player"), std::string::npos) << pf;
    EXPECT_EQ(pf.find("reports team"), std::string::npos) << pf;
  }

  // The replacement: nao6 takes player 5 from nao5, without a restart.
  Process replace({(bin / "naostack").string(), "replace", "nao6", "--robots", robots, "--wait", "15", "--team-port",
                   std::to_string(base + 2)},
                  {}, {.merge_stderr = true});
  ASSERT_EQ(replace.wait(30s), 0) << replace.out();
  const std::string out = replace.out();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("all +([0-9.]+) s"))) << out;
  EXPECT_LT(std::stod(m[1]), 5.0) << out;
  for (const char* what : {"team/health", "GameController returns", "team messages"}) {
    EXPECT_TRUE(std::regex_search(out, std::regex(std::string(what) + " +[0-9.]+ s"))) << what << "\n" << out;
  }
  std::cout << out;

  // After: nao6 is player 5 in its health, nao5 has given the number up, preflight agrees.
  EXPECT_EQ(number(health_of(bin, "nao6"), "player_number"), 5);
  EXPECT_EQ(number(health_of(bin, "nao5"), "player_number"), 0);
  {
    const std::string pf = preflight();
    EXPECT_NE(pf.find("reports player 0, robots.yaml says 5"), std::string::npos) << pf;
  }
  // The kept number survives a restart of nao6's stack.
  stacks[1]->stop(10s);
  EXPECT_NE(naostack::test::read_file(tmp / "target/nao6/var/identity-kept.yaml").find("player_number: 5"),
            std::string::npos);
  stacks[1] = run_robot("nao6");
  ASSERT_GE(stacks[1]->wait_for("all ready", 30s), 0) << stacks[1]->out();
  EXPECT_EQ(number(health_of(bin, "nao6"), "player_number"), 5);
  gc.stop();
  // The GameController heard returns of player 5 throughout and none without a number.
  const std::string report = gc.out();
  EXPECT_NE(report.find("\"5\": {"), std::string::npos) << report;
  EXPECT_EQ(report.find("\"0\": {"), std::string::npos) << "a robot without a number sent returns: " << report;
}
