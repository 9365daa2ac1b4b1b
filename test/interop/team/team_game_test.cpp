// Issue 18 acceptance: a team of robots, each in a network namespace of its own with its real
// nodes (identity, gamecontroller, team_comm in one naostack-node), a GameController simulator
// (naostack-gc-sim) on a 20-minute game at a sped-up clock, and the monitor in game mode on a
// laptop namespace, all on one LAN the test made. Checked: every message <= 128 bytes, the team
// never over its budget, no robot sending while penalized (after the GameController's next packet
// told it), every robot hearing its teammates, the monitor showing every robot from overheard
// messages and sending nothing. Needs root; skips where namespaces cannot be made.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <string>
#include <thread>

#include "test/support/netns.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
using naostack::test::Lan;
using naostack::test::Process;
using naostack::test::TempDir;

namespace {

constexpr int kTeam = 5;
constexpr double kSpeed = 20.0;  // 20 game minutes in about 75 s

// The number after "key": (with or without a space) at or after `from`; -1 when there is none.
long json_number(const std::string& json, const std::string& key, size_t from = 0)
{
  const std::regex re("\"" + key + "\": ?(-?[0-9]+)");
  std::smatch m;
  const std::string rest = json.substr(std::min(from, json.size()));
  return std::regex_search(rest, m, re) ? std::stol(m[1]) : -1;
}

void play(int players)
{
  Lan lan;
  if (!lan.unavailable().empty()) GTEST_SKIP() << lan.unavailable();
  const auto& gc = lan.add_host("g");
  const auto& laptop = lan.add_host("l");
  std::vector<const Lan::Host*> robots;
  for (int i = 1; i <= players; ++i) robots.push_back(&lan.add_host("r" + std::to_string(i)));
  ASSERT_TRUE(lan.error().empty()) << lan.error();

  TempDir tmp;
  std::string robots_yaml = "team_number: " + std::to_string(kTeam) + "\nrobots:\n";
  for (int i = 1; i <= players; ++i)
    robots_yaml += "  - {name: nao" + std::to_string(i) + ", address: " + robots[i - 1]->ip +
                   ", player: " + std::to_string(i) + "}\n";
  const std::string robots_file = tmp.write("robots.yaml", robots_yaml);

  // The robots: real nodes, their identity from the overlay naostack deploy would write.
  std::vector<std::unique_ptr<Process>> nodes;
  for (int i = 1; i <= players; ++i) {
    const std::string dir = "robot" + std::to_string(i);
    tmp.write(dir + "/identity.yaml", "team_number: " + std::to_string(kTeam) + "\nplayer_number: " +
                                          std::to_string(i) + "\ngoalkeeper: " + (i == 1 ? "true" : "false") + "\n");
    tmp.write(dir + "/team_comm.yaml",
              "broadcast_address: \"" + lan.broadcast() + "\"\nclock_speedup: " + std::to_string(kSpeed) + "\n");
    nodes.push_back(
        std::make_unique<Process>(lan.in(*robots[i - 1],
                                         {naostack::test::bin("naostack-node"), "--robot", "nao" + std::to_string(i),
                                          "--overlay", (tmp / dir).string(), "identity,gamecontroller,team_comm"}),
                                  std::map<std::string, std::string>{}, naostack::test::Stdio{true, false}));
  }
  // The monitor in game mode on the laptop: no DDS, a receive-only socket.
  Process monitor(lan.in(laptop, {naostack::test::bin("naostack-monitor"), "--game-mode", "--text", "--robots",
                                  robots_file, "--port", "18099"}),
                  {}, naostack::test::Stdio{true, false});
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const int64_t laptop_tx_before = lan.tx_packets(laptop);
  ASSERT_GE(laptop_tx_before, 0);

  const std::string report = (tmp / "report.json").string();
  Process game(lan.in(gc, {naostack::test::bin("naostack-gc-sim"), "--team", std::to_string(kTeam), "--players",
                           std::to_string(players), "--speed", std::to_string(kSpeed), "--broadcast", lan.broadcast(),
                           "--seed", std::to_string(players), "--penalties-per-min", "1.5", "--report", report}));
  ASSERT_EQ(game.wait(std::chrono::seconds(240)), 0) << game.err();

  // What each robot heard: its nao/team_messages, read inside its own namespace.
  for (int i = 1; i <= players; ++i) {
    Process echo(lan.in(*robots[i - 1], {naostack::test::bin("naostack-topic"), "echo", "nao/team_messages", "--robot",
                                         "nao" + std::to_string(i), "--count", "1", "--timeout", "10"}));
    ASSERT_EQ(echo.wait(std::chrono::seconds(20)), 0) << "nao" << i << ": no nao/team_messages\n" << echo.err();
    const std::string line = echo.out();
    const auto mates = line.find("\"teammates\":");
    ASSERT_NE(mates, std::string::npos) << line;
    int heard = 0;
    for (int p = 1; p <= players; ++p) {
      if (p == i) continue;
      const auto at = line.find("{\"player_number\":" + std::to_string(p) + ",", mates);
      if (at != std::string::npos && json_number(line, "received", at) > 0) ++heard;
    }
    EXPECT_EQ(heard, players - 1) << "nao" << i << " heard " << heard << " teammates: " << line.substr(0, 800);
    for (const char* k : {"rejected_short", "rejected_oversized", "rejected_header", "rejected_version",
                          "rejected_foreign_team", "rejected_malformed"})
      EXPECT_EQ(json_number(line, k), 0) << "nao" << i << " dropped " << k;
    EXPECT_EQ(json_number(line, "player_number"), i);
  }

  const std::string r = naostack::test::read_file(report);
  SCOPED_TRACE(r);
  std::cout << players << " robots, the GameController's report: " << r << "\n";
  EXPECT_NE(r.find("\"finished\": true"), std::string::npos) << "the game did not finish";
  EXPECT_LE(json_number(r, "max_size"), 128);
  EXPECT_EQ(json_number(r, "oversized"), 0);
  EXPECT_EQ(json_number(r, "over_budget"), 0);
  EXPECT_GE(json_number(r, "budget_left"), 0);
  EXPECT_EQ(json_number(r, "malformed"), 0);
  long penalties = 0;
  for (int p = 1; p <= players; ++p) {
    const auto at = r.find("\"" + std::to_string(p) + "\": {");
    ASSERT_NE(at, std::string::npos) << "player " << p << " not in the report";
    EXPECT_GT(json_number(r, "messages", at), 0) << "player " << p << " sent nothing";
    EXPECT_EQ(json_number(r, "while_penalized", at), 0) << "player " << p << " sent while penalized";
    EXPECT_GT(json_number(r, "returns", at), 0) << "player " << p << " sent no return packet";
    penalties += json_number(r, "penalties", at);
  }
  EXPECT_GT(penalties, 0) << "the game had no penalty: the test would not show what it claims";

  // The monitor: every robot from overheard messages, and not one packet sent by the laptop.
  const std::string table = monitor.out();
  for (int i = 1; i <= players; ++i) {
    EXPECT_TRUE(
        std::regex_search(table, std::regex("\nnao" + std::to_string(i) + " +online +" + std::to_string(i) + " ")))
        << "monitor does not show nao" << i << " online as player " << i << ":\n"
        << table.substr(table.size() > 3000 ? table.size() - 3000 : 0);
  }
  EXPECT_EQ(lan.tx_packets(laptop), laptop_tx_before) << "the monitor in game mode sent packets";
  for (auto& n : nodes) EXPECT_TRUE(n->running()) << "a robot's naostack-node died:\n" << n->out();
}

}  // namespace

TEST(TeamGame, FiveRobotsKeepTheRulesAndTheMonitorOnlyListens)
{
  play(5);
}

TEST(TeamGame, SevenRobotsKeepTheRulesAndTheMonitorOnlyListens)
{
  play(7);
}
