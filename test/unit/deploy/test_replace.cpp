// naostack replace's plan (deploy/replace.hpp): who takes the number, who gives it up, and the
// goalkeeper rule; robots.yaml's goalkeeper and substitute keys.
#include <gtest/gtest.h>

#include "deploy/replace.hpp"

using namespace naostack::deploy;

namespace {

const char* kTeam =
    "team_number: 5\n"
    "network: {subnet: 10.0.5.0/24}\n"
    "robots:\n"
    "  - {name: nao1, address: 10.0.5.11, player: 1}\n"
    "  - {name: nao2, address: 10.0.5.12, player: 2}\n"
    "  - {name: nao6, address: 10.0.5.16, player: 2, substitute: true}\n";

}  // namespace

TEST(Replace, TheSubstituteTakesItsNumberAndTheHolderGivesItUp)
{
  const auto rf = parse_robots(kTeam, "/cfg/robots.yaml");
  EXPECT_TRUE(rf.find("nao1")->goalkeeper);  // player 1 keeps goal unless robots.yaml says otherwise
  EXPECT_FALSE(rf.find("nao2")->goalkeeper);
  EXPECT_EQ(rf.find("nao6")->deployed_player(), 0);  // a substitute is deployed without a number
  const std::map<std::string, ReportedIdentity> now{{"nao1", {5, 1, true}},
                                                    {"nao2", {5, 2, false}},
                                                    {"nao6", {5, 0, false}}};
  const auto c = replacement_for(rf, {"nao6", std::nullopt, std::nullopt}, now);
  EXPECT_EQ(c.robot, "nao6");
  EXPECT_EQ(c.team, 5);
  EXPECT_EQ(c.player, 2);
  EXPECT_FALSE(c.goalkeeper);
  const auto ups = give_ups(c, now);
  ASSERT_EQ(ups.size(), 1u);
  EXPECT_EQ(ups[0].robot, "nao2");
  EXPECT_EQ(ups[0].player, 0);
}

TEST(Replace, ReplacingTheGoalkeeperKeepsGoal)
{
  const auto rf = parse_robots(kTeam, "/cfg/robots.yaml");
  const std::map<std::string, ReportedIdentity> now{{"nao1", {5, 1, true}}};
  const auto c = replacement_for(rf, {"nao6", 1, std::nullopt}, now);
  EXPECT_EQ(c.player, 1);
  EXPECT_TRUE(c.goalkeeper);
  EXPECT_FALSE(replacement_for(rf, {"nao6", 1, false}, now).goalkeeper);  // --field-player
  // Nobody reports it: robots.yaml's holder of the number decides.
  EXPECT_TRUE(replacement_for(rf, {"nao6", 1, std::nullopt}, {}).goalkeeper);
}

TEST(Replace, UnknownRobotsAndNumbersAreNamed)
{
  const auto rf = parse_robots(kTeam, "/cfg/robots.yaml");
  try {
    replacement_for(rf, {"nao9", std::nullopt, std::nullopt}, {});
    FAIL();
  } catch (const RobotsError& e) {
    EXPECT_NE(std::string(e.what()).find("no robot 'nao9'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(replacement_for(rf, {"nao6", 21, std::nullopt}, {}), RobotsError);
  // Another team's robot with the number is not asked to give it up.
  const auto c = replacement_for(rf, {"nao6", std::nullopt, std::nullopt}, {});
  EXPECT_TRUE(give_ups(c, {{"other", {6, 2, false}}}).empty());
  // A substitute cannot keep goal.
  EXPECT_THROW(parse_robots("team_number: 5\nnetwork: {subnet: 10.0.5.0/24}\nrobots:\n"
                            "  - {name: a, address: 10.0.5.11, player: 1, substitute: true, goalkeeper: true}\n",
                            "/cfg/robots.yaml"),
               RobotsError);
}
