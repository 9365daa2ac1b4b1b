// A GameController stand-in for tests and the sim (naostack-gc-sim): a seeded game of two
// halves on a clock that may run faster than real time, with kick-offs after goals, random
// penalties of the own team's players, the team-message budget counted as GameController3 counts
// it (STANDBY, READY, SET, PLAYING) and the rule checks of issue 18: message size, budget, messages
// of penalized players. Plain C++, no sockets (main.cpp has them), no DDS.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "services/gamecontroller/gc_protocol.hpp"

namespace naostack::gc_sim {

struct GameOptions {
  int team = 5;
  int opponent = 6;
  int players = 5;                 // own players on the field (1..players); the rest are substitutes
  double half_s = 600;             // game seconds
  double ready_s = 45;             // READY before each kick-off
  double set_s = 5;                // SET before each kick-off
  double half_time_s = 30;         // FINISHED between the halves (uncounted)
  int goals_per_half = 2;          // kick-offs after goals (at random times)
  double penalties_per_min = 1.0;  // own-team penalties per game minute while PLAYING
  double penalty_s = 45;           // game seconds a penalty lasts
  uint16_t budget = 1200;
  uint32_t seed = 1;
  uint8_t version = 18;
  // A message of a penalized player counts as a violation only when the penalty is older than
  // this (real seconds): a robot learns of it from the next packet (2 Hz).
  double penalty_grace_real_s = 0.8;
};

struct PlayerReport {
  uint64_t messages = 0;         // accepted team messages of this player
  uint64_t while_penalized = 0;  // sent after the grace while penalized
  uint64_t returns = 0;          // return packets
  uint64_t penalties = 0;
};

struct Report {
  uint64_t messages = 0;     // datagrams on the team port
  uint64_t counted = 0;      // counted against the budget
  uint64_t over_budget = 0;  // counted while the budget was 0
  uint64_t oversized = 0;    // more than 128 bytes
  uint64_t malformed = 0;    // not a team message of the own team (naostack's format)
  size_t max_size = 0;
  int budget_left = 0;
  std::map<int, PlayerReport> players;
  bool finished = false;
  std::string json() const;
};

class Game {
public:
  explicit Game(const GameOptions& o);
  // Advances the game clock by `game_dt` seconds (real time x speed-up), at real time `real_s`.
  void advance(double game_dt, double real_s);
  // The packet the GameController would send now.
  gamecontroller::ControlData packet();
  // A datagram on the team port at real time `real_s`.
  void team_message(const uint8_t* data, size_t len, double real_s);
  // A return packet.
  void return_packet(const uint8_t* data, size_t len);
  const Report& report() const { return report_; }
  bool finished() const { return report_.finished; }
  uint8_t state() const { return state_; }

private:
  void kickoff();     // READY before a kick-off
  void start_half();  // a kick-off and this half's goal times
  GameOptions o_;
  std::mt19937 rng_;
  uint8_t state_ = gamecontroller::kStateInitial;
  bool first_half_ = true;
  double phase_left_s_ = 0;    // of READY / SET / half time
  double clock_s_ = 0;         // game seconds remaining in the half
  std::vector<double> goals_;  // remaining goal times of this half (clock seconds remaining)
  double initial_left_s_ = 3;  // INITIAL before the first READY
  uint8_t packet_number_ = 0;
  int budget_ = 0;
  struct Penalty {
    double left_s = 0;        // game seconds
    double since_real_s = 0;  // when it started (real)
  };
  std::array<Penalty, gamecontroller::kMaxPlayers> pen_{};
  Report report_;
};

}  // namespace naostack::gc_sim
