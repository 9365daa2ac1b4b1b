#include "deploy/replace.hpp"

namespace naostack::deploy {

IdentityChange replacement_for(const RobotsFile& rf, const ReplaceRequest& req,
                               const std::map<std::string, ReportedIdentity>& reported)
{
  const RobotEntry* r = rf.find(req.robot);
  if (!r) throw RobotsError(rf.file.string() + ": no robot '" + req.robot + "' (naostack replace ROBOT)");
  IdentityChange c;
  c.robot = r->name;
  c.team = rf.team_number;
  c.player = req.player.value_or(r->player);
  if (c.player < 1 || c.player > 20)
    throw RobotsError("--player " + std::to_string(c.player) + ": a player number is 1..20");
  // Keeps goal if the robot it replaces did; else what robots.yaml says of that number.
  bool keeper = false;
  bool known = false;
  for (const auto& [name, id] : reported) {
    if (name != c.robot && id.team == c.team && id.player == c.player) {
      keeper = keeper || id.goalkeeper;
      known = true;
    }
  }
  if (!known) {
    for (const auto& o : rf.robots) {
      if (o.player == c.player && !o.substitute) keeper = o.goalkeeper;
    }
  }
  c.goalkeeper = req.goalkeeper.value_or(keeper);
  return c;
}

std::vector<IdentityChange> give_ups(const IdentityChange& taken,
                                     const std::map<std::string, ReportedIdentity>& reported)
{
  std::vector<IdentityChange> out;
  for (const auto& [name, id] : reported) {
    if (name == taken.robot || id.team != taken.team || id.player != taken.player) continue;
    out.push_back({name, taken.team, 0, false});
  }
  return out;
}

}  // namespace naostack::deploy
