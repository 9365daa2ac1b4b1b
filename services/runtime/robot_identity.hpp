// The robot's identity as nao/identity gives it (issue 18): what a node follows
// (Node::follow_identity) and what DDS-free code that needs the numbers is handed. Header only,
// no DDS.
#pragma once

#include <cstdint>
#include <string>

namespace naostack::runtime {

struct RobotIdentity {
  int team_number = 0;    // 0: not assigned
  int player_number = 0;  // 0: not assigned
  bool goalkeeper = false;
  uint32_t revision = 0;  // 0: no nao/identity has arrived yet
  std::string source;     // "config", "kept", "request <id> from <who>"
};

}  // namespace naostack::runtime
