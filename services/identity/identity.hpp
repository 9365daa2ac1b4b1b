// The robot's identity (issue 18): team number, player number and whether it is the goalkeeper,
// one for the whole robot. Plain C++, no DDS: the identity node (node.hpp) publishes it on
// nao/identity, every node that needs a number follows that topic (runtime::Node::follow_identity)
// and keeps no key of its own.
//
// Where it comes from, in order:
//   1. config/identity.yaml with the overlay `naostack deploy` writes (identity/identity.yaml);
//   2. a number given at run time (`naostack replace`, team/identity_request), kept in
//      `kept_file` so that a restart of the stack keeps it; deploying again removes that file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "services/runtime/param_table.hpp"

namespace naostack::identity {

inline constexpr int kMaxPlayer = 20;  // RoboCupGameControlData MAX_NUM_PLAYERS

struct Identity {
  int team_number = 0;    // 0: not assigned
  int player_number = 0;  // 1..20; 0: not assigned (a substitute without a number)
  bool goalkeeper = false;
  bool operator==(const Identity&) const = default;
};

struct Params {
  int team_number;
  int player_number;
  bool goalkeeper;
  std::string kept_file;  // where a run-time identity is kept; "" keeps none
  Identity identity() const { return {team_number, player_number, goalkeeper}; }
};
const runtime::ParamTable<Params>& params_table();

// "" when `id` is one a robot may take, else why not (naming the field).
std::string check(const Identity& id);

// "team 5, player 3 (goalkeeper)" / "team 5, no player number".
std::string describe(const Identity& id);

// The identity kept in `file`: nullopt when there is none. A file that is there but broken gives
// nullopt and `error` naming the file and what is wrong (the configured identity then holds).
std::optional<Identity> load_kept(const std::filesystem::path& file, std::string& error);

// Writes `id` to `file` atomically (a temporary file renamed over it): a crash leaves the old
// file or the new one, never half of one. Throws std::runtime_error naming the file.
void save_kept(const std::filesystem::path& file, const Identity& id, const std::string& source);

}  // namespace naostack::identity
