// A whole SPL game at a virtual clock for the team-message budget planner (issue 18): a
// GameController that runs the states and the clock, counts every team message sent in a counted
// state against the budget (as GameController3 does) and sends a packet every 0.5 s, some of which
// a robot misses; robots that plan with their own BudgetPlanner from the packets they received,
// have news or not, and get penalized at random. Used by the unit test (which asserts on the
// result) and bench_team_comm (which reports it). No network: one process, one clock.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "services/team_comm/budget.hpp"

namespace naostack::test {

struct TeamGameScript {
  int robots = 5;
  uint64_t seed = 1;
  int goals_first_half = 2;  // at random times of the half
  int goals_second_half = 3;
  bool playoff = false;
  bool draw = false;             // with playoff: extra halves (as planned by the params) and a shoot-out follow
  double shootout_s = 0;         // counted time of the shoot-out the GameController runs (0: none)
  bool added_minute = false;     // one minute of added time in the second half (+60 messages)
  double penalties_per_min = 1;  // team-wide, 45 s each, during PLAYING
  double packet_loss = 0.05;     // share of GameController packets a robot misses
  int budget = 1200;
};

struct TeamGameRobot {
  int sent = 0;
  int counted = 0;                 // of them in a counted state
  int sent_known_penalized = 0;    // while its last packet said it was penalized
  int sent_penalized_settled = 0;  // more than 1 s (two packets) into a penalty
  double max_active_gap_s = 0;     // longest silence while playing in a counted state, not penalized
};

struct TeamGameResult {
  int budget_start = 0;
  int budget_end = 0;
  int lowest_budget = 0;
  int over_budget = 0;  // messages counted with a budget of 0 (each costs the team its score)
  int counted = 0;
  double counted_s = 0;  // time in counted states
  double game_s = 0;
  int penalties = 0;
  std::vector<TeamGameRobot> robots;
  double msgs_per_robot_min() const { return counted_s > 0 ? counted / (robots.size() * counted_s / 60.0) : 0.0; }
};

inline TeamGameResult run_team_game(const team_comm::BudgetParams& params, const TeamGameScript& s)
{
  constexpr double kDt = 0.02;
  constexpr double kPacketPeriod = 0.5;
  constexpr double kPenaltyS = 45;
  constexpr uint8_t kInitial = 0, kReady = 1, kSet = 2, kPlaying = 3, kFinished = 4, kStandby = 5;
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u01(0, 1);

  struct Robot {
    team_comm::BudgetPlanner planner;
    bool news = true;
    double news_toggle_s = 0;
    double penalty_until = -1;  // GameController truth
    double penalty_from = -1;
    bool knows_penalized = false;
    double quiet_since = 0;  // last send, or when it last became able to play
    TeamGameRobot log;
  };
  std::vector<Robot> robots;
  for (int i = 0; i < s.robots; ++i) {
    robots.push_back(Robot{team_comm::BudgetPlanner(params), true, 5.0 + 3 * i, -1, -1, false, 0, TeamGameRobot{}});
  }

  TeamGameResult out;
  out.budget_start = out.budget_end = out.lowest_budget = s.budget;
  int budget = s.budget;
  double t = 0;
  double next_packet = 0;

  // The GameController's view.
  uint8_t state = kInitial, phase = team_comm::kGamePhaseNormal;
  bool first_half = true;
  double clock = params.half_s;

  auto step = [&](bool clock_runs) {
    const bool counted = team_comm::counted_state(state);
    if (counted) out.counted_s += kDt;
    if (clock_runs) clock -= kDt;
    for (auto& r : robots) {
      if (r.penalty_until >= 0 && t >= r.penalty_until) {
        r.penalty_until = -1;
        r.quiet_since = t + 1.0;  // it learns from the next packets
      }
      if (t >= r.news_toggle_s) {
        r.news = !r.news;
        r.news_toggle_s = t + 5 + 25 * u01(rng);
      }
    }
    if (t >= next_packet) {
      next_packet += kPacketPeriod;
      int active = 0;
      for (const auto& r : robots) active += r.penalty_until < 0;
      for (auto& r : robots) {
        if (u01(rng) < s.packet_loss) continue;
        team_comm::GameInput in;
        in.budget = static_cast<uint16_t>(budget);
        in.state = state;
        in.game_phase = phase;
        in.first_half = first_half;
        in.secs_remaining = static_cast<int16_t>(std::floor(clock));
        in.playoff = s.playoff;
        in.active_players = active;
        in.own_penalized = r.penalty_until >= 0;
        r.knows_penalized = in.own_penalized;
        r.planner.update(in, t);
      }
    }
    for (auto& r : robots) {
      const bool penalized = r.penalty_until >= 0;
      if (counted && state == kPlaying && !penalized && t > r.quiet_since) {
        r.log.max_active_gap_s = std::max(r.log.max_active_gap_s, t - r.quiet_since);
      }
      if (!r.planner.may_send(t, r.news)) continue;
      r.planner.sent(t);
      ++r.log.sent;
      r.quiet_since = std::max(r.quiet_since, t);
      if (r.knows_penalized) ++r.log.sent_known_penalized;
      if (penalized && t - r.penalty_from > 1.0) ++r.log.sent_penalized_settled;
      if (counted) {
        ++r.log.counted;
        ++out.counted;
        if (budget == 0) {
          ++out.over_budget;
        } else {
          --budget;
        }
      }
    }
    out.lowest_budget = std::min(out.lowest_budget, budget);
    t += kDt;
  };
  auto run_state = [&](uint8_t st, double seconds, bool clock_runs = false) {
    state = st;
    for (const double end = t + seconds; t < end;) step(clock_runs);
  };
  // A kick-off: STANDBY (only before a half), READY, SET, then PLAYING.
  auto kickoff = [&](bool standby) {
    if (standby) run_state(kStandby, 10 + 5 * u01(rng));
    run_state(kReady, 30 + 15 * u01(rng));
    run_state(kSet, 3 + 5 * u01(rng));
  };
  // One half of `len` seconds with `goals` goals; penalties at random while playing.
  auto half = [&](double len, int goals) {
    clock = len;
    run_state(kInitial, 20);
    kickoff(true);
    std::vector<double> goal_at;
    for (int g = 0; g < goals; ++g) goal_at.push_back(len * (0.05 + 0.9 * u01(rng)));
    std::sort(goal_at.begin(), goal_at.end());
    size_t next_goal = 0;
    state = kPlaying;
    bool added = false;
    while (clock > 0) {
      if (next_goal < goal_at.size() && len - clock >= goal_at[next_goal]) {
        ++next_goal;
        kickoff(false);
        state = kPlaying;
      }
      if (s.added_minute && !first_half && !added && clock < 30) {
        added = true;
        clock += 60;
        budget += 60;
      }
      if (u01(rng) < s.penalties_per_min / 60.0 * kDt) {
        auto& r = robots[static_cast<size_t>(rng() % robots.size())];
        if (r.penalty_until < 0) {
          r.penalty_until = t + kPenaltyS;
          r.penalty_from = t;
          ++out.penalties;
        }
      }
      step(true);
    }
    run_state(kFinished, 60);
  };

  half(params.half_s, s.goals_first_half);
  first_half = false;
  half(params.half_s, s.goals_second_half);
  if (s.playoff && s.draw) {
    if (params.overtime_halves > 0) {
      phase = team_comm::kGamePhaseOvertime;
      for (int h = 0; h < static_cast<int>(params.overtime_halves); ++h) {
        first_half = h == 0;
        half(params.overtime_half_s, 0);
      }
    }
    if (s.shootout_s > 0) {
      phase = team_comm::kGamePhasePenaltyShoot;
      clock = 0;
      for (double left = s.shootout_s; left > 0; left -= 40) {
        run_state(kSet, 10);
        run_state(kPlaying, 30);
      }
      run_state(kFinished, 30);
    }
  }
  out.budget_end = budget;
  out.game_s = t;
  for (const auto& r : robots) out.robots.push_back(r.log);
  return out;
}

}  // namespace naostack::test
