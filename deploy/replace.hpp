// `naostack replace ROBOT [--player N]` (issue 18, paper §5: a booted replacement ready to play in
// under 30 s): which identity requests the laptop sends. The robot taking a number gets it; every
// other robot of the team that reports that number gives it up (player 0). Plain C++, no DDS:
// the command (naostack_main.cpp) sends the requests on team/identity_request and measures when
// the robot's health, GameController returns and team messages carry the number.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "deploy/robots.hpp"

namespace naostack::deploy {

struct IdentityChange {
  std::string robot;
  int team = 0;
  int player = 0;  // 0: gives its number up
  bool goalkeeper = false;
};

struct ReplaceRequest {
  std::string robot;               // the robot that is to take the number
  std::optional<int> player;       // default: its robots.yaml player number
  std::optional<bool> goalkeeper;  // default: the goalkeeper flag of the robot it replaces, else robots.yaml's
};

// What a robot reports now (team/health): team and player number, goalkeeper.
struct ReportedIdentity {
  int team = 0;
  int player = 0;
  bool goalkeeper = false;
  uint32_t revision = 0;  // RobotHealth.identity_revision: a change shows as a new revision
};

// The change for the robot itself. Throws RobotsError naming the problem (unknown robot, number
// out of 1..20).
IdentityChange replacement_for(const RobotsFile& rf, const ReplaceRequest& req,
                               const std::map<std::string, ReportedIdentity>& reported);

// The robots that must give `taken` up: every other robot that reports the same team and player.
std::vector<IdentityChange> give_ups(const IdentityChange& taken,
                                     const std::map<std::string, ReportedIdentity>& reported);

}  // namespace naostack::deploy
