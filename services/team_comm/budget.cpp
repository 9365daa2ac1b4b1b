#include "services/team_comm/budget.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace naostack::team_comm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// RoboCupGameControlData states (services/gamecontroller/gc_protocol.hpp).
constexpr uint8_t kInitial = 0;
constexpr uint8_t kReady = 1;
constexpr uint8_t kSet = 2;
constexpr uint8_t kPlaying = 3;
constexpr uint8_t kStandby = 5;

}  // namespace

bool counted_state(uint8_t state)
{
  return state == kReady || state == kSet || state == kPlaying || state == kStandby;
}

const runtime::ParamTable<BudgetParams>& budget_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<BudgetParams>()
          .number("reserve", &BudgetParams::reserve, in(0, 65535), "messages",
                  "never planned: kept for the estimate's errors and the GameController's state lag")
          .number("half_s", &BudgetParams::half_s, above(0), "s", "length of a half on the clock")
          .number("kickoff_s", &BudgetParams::kickoff_s, at_least(0), "s",
                  "counted time around one kick-off that is not on the clock (STANDBY, READY, SET)")
          .number("goals_per_half", &BudgetParams::goals_per_half, at_least(0), "goals",
                  "kick-offs after goals planned for in a half")
          .number("overtime_halves", &BudgetParams::overtime_halves, in(0, 4), "halves",
                  "extra halves planned for in a play-off game (0: a draw goes to the penalty shoot-out)")
          .number("overtime_half_s", &BudgetParams::overtime_half_s, at_least(0), "s", "length of an extra half")
          .number("shootout_s", &BudgetParams::shootout_s, at_least(0), "s",
                  "counted time planned for a penalty shoot-out in a play-off game")
          .number("min_horizon_s", &BudgetParams::min_horizon_s, above(0), "s",
                  "the counted time still to come is never estimated below this")
          .number("min_period_s", &BudgetParams::min_period_s, above(0), "s", "never more than one message per this")
          .number("heartbeat_period_s", &BudgetParams::heartbeat_period_s, above(0), "s",
                  "a robot with nothing new sends this often (or at its share of the budget, if slower)")
          .number("uncounted_period_s", &BudgetParams::uncounted_period_s, at_least(0), "s",
                  "in INITIAL, FINISHED or without a GameController, one message per this (0: silent)")
          .number("gc_timeout_s", &BudgetParams::gc_timeout_s, above(0), "s",
                  "no GameController packet for this long in a counted state: heartbeats only")
          .rule("heartbeat_period_s",
                [](const BudgetParams& p) {
                  return p.heartbeat_period_s >= p.min_period_s ? "" : "must not be shorter than min_period_s";
                })
          .rule("overtime_half_s", [](const BudgetParams& p) {
            return p.overtime_halves == 0 || p.overtime_half_s > 0 ? "" : "must be > 0 when overtime_halves > 0";
          });
  return t;
}

void BudgetParams::validate() const
{
  if (const std::string what = budget_table().check(*this); !what.empty()) {
    throw std::invalid_argument("team_comm budget: " + what);
  }
}

BudgetPlanner::BudgetPlanner(const BudgetParams& params) : p_(params)
{
  p_.validate();
  plan_.interval_s = kInf;
  plan_.heartbeat_s = kInf;
}

double BudgetPlanner::counted_time_to_come(const GameInput& in, double shootout_elapsed_s) const
{
  // The packet does not say how far a shoot-out is: the time since it began counts down the plan.
  if (in.game_phase == kGamePhasePenaltyShoot)
    return in.playoff ? std::max(0.0, p_.shootout_s - shootout_elapsed_s) : 0.0;
  const bool overtime = in.game_phase == kGamePhaseOvertime;
  // Kick-offs after goals in a half of `len` seconds of which `left` are still on the clock.
  auto goal_kickoffs_s = [&](double left, double len) {
    const double share = len > 0 ? std::clamp(left / len, 0.0, 1.0) : 0.0;
    return p_.goals_per_half * (len / p_.half_s) * share * p_.kickoff_s;
  };
  auto whole_half_s = [&](double len) { return len + p_.kickoff_s + goal_kickoffs_s(len, len); };

  // This half: the clock still to run, the goals it may bring, and its own kick-off while that is
  // still to come.
  const double len = overtime ? p_.overtime_half_s : p_.half_s;
  const double left = std::max(0.0, static_cast<double>(in.secs_remaining));
  double t = left + goal_kickoffs_s(left, len);
  if (in.state == kInitial || in.state == kStandby || in.state == kReady || in.state == kSet) t += p_.kickoff_s;

  // The halves after this one. A timeout (game phase TIMEOUT) is planned as a normal half: if it
  // was taken in overtime, the estimate is only higher.
  if (!overtime) {
    if (in.first_half) t += whole_half_s(p_.half_s);
    if (in.playoff) {
      t += p_.overtime_halves * whole_half_s(p_.overtime_half_s);
      t += p_.shootout_s;
    }
  } else {
    // Extra halves are numbered like the normal ones: first_half in the first of them.
    const double after = in.first_half ? std::max(0.0, p_.overtime_halves - 1) : 0.0;
    t += after * whole_half_s(p_.overtime_half_s);
    if (in.playoff) t += p_.shootout_s;
  }
  return t;
}

void BudgetPlanner::update(const GameInput& in, double now_s)
{
  if (in.game_phase != kGamePhasePenaltyShoot) {
    shootout_start_s_ = -1;
  } else if (shootout_start_s_ < 0) {
    shootout_start_s_ = now_s;
  }
  in_ = in;
  has_game_ = true;
  packet_s_ = now_s;
  plan_ = Plan{};
  plan_.counted = counted_state(in.state);
  const double shootout_elapsed = shootout_start_s_ < 0 ? 0.0 : now_s - shootout_start_s_;
  plan_.horizon_s = std::max(p_.min_horizon_s, counted_time_to_come(in, shootout_elapsed));
  plan_.spendable = std::max(0, static_cast<int>(in.budget) - p_.reserve);
  plan_.team_rate_hz = plan_.spendable / plan_.horizon_s;
  const int senders = std::max(1, in.active_players);
  plan_.interval_s = plan_.team_rate_hz > 0 ? std::max(p_.min_period_s, senders / plan_.team_rate_hz) : kInf;
  plan_.heartbeat_s = std::max(p_.heartbeat_period_s, plan_.interval_s);
}

double BudgetPlanner::interval(double now_s, bool has_news) const
{
  const double uncounted = p_.uncounted_period_s > 0 ? std::max(p_.uncounted_period_s, p_.min_period_s) : kInf;
  if (!has_game_) return uncounted;  // no GameController: practice, nothing is counted
  if (in_.own_penalized) return kInf;
  if (!plan_.counted) return uncounted;
  // A counted state without fresh packets: the GameController may be counting on a budget we no
  // longer see, so only the slowest rate of the last plan.
  if (now_s - packet_s_ > p_.gc_timeout_s) return plan_.heartbeat_s;
  return has_news ? plan_.interval_s : plan_.heartbeat_s;
}

bool BudgetPlanner::may_send(double now_s, bool has_news) const
{
  return now_s >= next_send_s(now_s, has_news);
}

double BudgetPlanner::next_send_s(double now_s, bool has_news) const
{
  const double iv = interval(now_s, has_news);
  if (iv == kInf) return kInf;
  return std::max(now_s, last_sent_s_ + iv);
}

void BudgetPlanner::sent(double now_s)
{
  last_sent_s_ = now_s;
}

}  // namespace naostack::team_comm
