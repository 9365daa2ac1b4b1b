// When a robot may send a team message (issue 18), plain C++ without DDS.
//
// The GameController counts each team's messages in STANDBY, READY, SET and PLAYING
// (GameController3 since v4.0.0 counts STANDBY; messages in INITIAL and FINISHED are not counted,
// nor, in GameController3's team_message action, in the penalty shoot-out) against a budget of
// 1200 per game plus 60 per minute of added time, and every packet carries what is left
// (TeamInfo::message_budget). A message over the budget costs the team its score.
//
// The rule (docs/team-messages.md has a worked example): on every GameController packet
//   team rate   = (remaining budget - reserve) / counted seconds still to come (estimated high)
//   robot share = team rate / robots sending (own players not penalized)
//   interval    = 1 / robot share, at least min_period_s
// A robot with news sends once per interval; one without sends a heartbeat every
// max(heartbeat_period_s, interval). A penalized robot sends nothing. What a quiet or penalized
// robot does not spend stays in the budget, and the next packet's larger remaining budget raises
// everyone's share: the plan corrects itself from the GameController's own count.
#pragma once

#include <cstdint>

#include "services/runtime/param_table.hpp"

namespace naostack::team_comm {

// RoboCupGameControlData values the planner reads (services/gamecontroller/gc_protocol.hpp has the
// states; game phases from GameController3's RoboCupGameControlData.h).
inline constexpr uint8_t kGamePhaseNormal = 0;
inline constexpr uint8_t kGamePhasePenaltyShoot = 1;
inline constexpr uint8_t kGamePhaseOvertime = 2;
inline constexpr uint8_t kGamePhaseTimeout = 3;

// Whether the GameController counts team messages sent in `state` (INITIAL 0, READY 1, SET 2,
// PLAYING 3, FINISHED 4, STANDBY 5).
bool counted_state(uint8_t state);

struct BudgetParams {
  int reserve;                // messages never planned: kept for the estimate's errors
  double half_s;              // length of a half on the clock
  double kickoff_s;           // counted time around one kick-off that is not on the clock
  double goals_per_half;      // kick-offs after goals planned for in a half
  double overtime_halves;     // extra halves planned for in a play-off game (0: none)
  double overtime_half_s;     // length of an extra half
  double shootout_s;          // counted time planned for a penalty shoot-out in a play-off game
  double min_horizon_s;       // the counted time to come is never estimated below this
  double min_period_s;        // never more than one message per this
  double heartbeat_period_s;  // a robot with nothing new sends this often (or at its share, if slower)
  double uncounted_period_s;  // INITIAL, FINISHED, no GameController: this often (0: silent)
  double gc_timeout_s;        // no packet for this long: the plan is stale, heartbeats only

  // Throws std::invalid_argument naming the key when a value is outside budget_table()'s limits.
  void validate() const;
};

// Keys, limits, units and meaning of BudgetParams (config/team_comm.yaml under "budget.").
const runtime::ParamTable<BudgetParams>& budget_table();

// The latest GameController packet as the planner needs it.
struct GameInput {
  uint16_t budget = 0;         // TeamInfo::message_budget of the own team
  uint8_t state = 0;           // ControlData::state
  uint8_t game_phase = 0;      // ControlData::game_phase
  bool first_half = true;      // ControlData::first_half
  int16_t secs_remaining = 0;  // in the half (negative: added time)
  int16_t secondary_time = 0;  // READY: seconds left of it (not used: kickoff_s is the high estimate)
  bool playoff = false;        // competition_phase PLAYOFF (version 18): overtime and a shoot-out may follow a draw
  int active_players = 1;      // own players (of players_per_team) with penalty 0; substitutes are penalized
  bool own_penalized = false;
};

// The plan made from one packet.
struct Plan {
  bool counted = false;     // the state counts messages
  double horizon_s = 0;     // counted seconds estimated still to come
  double team_rate_hz = 0;  // messages per second for the whole team
  double interval_s = 0;    // this robot's interval with news (inf: none)
  double heartbeat_s = 0;   // this robot's interval without news (inf: none)
  int spendable = 0;        // remaining budget above the reserve
};

class BudgetPlanner {
public:
  explicit BudgetPlanner(const BudgetParams& params);

  // Re-plans from a GameController packet received at `now_s` (monotonic seconds).
  void update(const GameInput& in, double now_s);
  // Whether this robot may send now; `has_news`: something changed since its last message.
  bool may_send(double now_s, bool has_news) const;
  // The earliest time may_send(., has_news) becomes true (inf: not before the next packet).
  double next_send_s(double now_s, bool has_news) const;
  // This robot sent a message at `now_s`.
  void sent(double now_s);

  const Plan& plan() const { return plan_; }
  const BudgetParams& params() const { return p_; }
  bool has_game() const { return has_game_; }

  // Counted seconds still to come after `in` (the estimate the plan divides by), without the
  // horizon floor; `shootout_elapsed_s`: time since a penalty shoot-out began. Public for tests
  // and the docs' worked example.
  double counted_time_to_come(const GameInput& in, double shootout_elapsed_s = 0) const;

private:
  double interval(double now_s, bool has_news) const;

  BudgetParams p_;
  GameInput in_;
  bool has_game_ = false;
  double packet_s_ = 0;
  double shootout_start_s_ = -1;  // when the penalty shoot-out phase was first seen (-1: not in it)
  double last_sent_s_ = -1e300;
  Plan plan_;
};

}  // namespace naostack::team_comm
