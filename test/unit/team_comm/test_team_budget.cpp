// The message-budget planner (docs/team-messages.md): its rule on single packets with the real
// config/team_comm.yaml, and whole 20-minute games at a virtual clock (test/support/team_game.hpp)
// with 5 and 7 robots: the team never exceeds the GameController's budget, the reserve holds to
// the end, a robot that knows it is penalized sends nothing, every robot able to play keeps
// sending at least at the heartbeat rate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "services/team_comm/budget.hpp"
#include "services/team_comm/params.hpp"
#include "test/support/params.hpp"
#include "test/support/team_game.hpp"

namespace tc = naostack::team_comm;
namespace test = naostack::test;

namespace {

tc::Params config()
{
  return test::service_params(tc::params_table(), "team_comm");
}

tc::GameInput playing(uint16_t budget, int16_t secs, bool first_half, int active)
{
  tc::GameInput in;
  in.budget = budget;
  in.state = 3;
  in.first_half = first_half;
  in.secs_remaining = secs;
  in.active_players = active;
  return in;
}

}  // namespace

TEST(TeamBudgetParams, TheShippedYamlReadsAndBadValuesAreNamed)
{
  const auto p = config();
  EXPECT_EQ(p.budget.half_s, 600);
  EXPECT_EQ(p.reorder_window, 64);
  EXPECT_NO_THROW(p.budget.validate());
  auto b = p.budget;
  b.heartbeat_period_s = b.min_period_s / 2;
  try {
    b.validate();
    FAIL() << "accepted a heartbeat shorter than min_period_s";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("heartbeat_period_s"), std::string::npos) << e.what();
  }
  b = p.budget;
  b.half_s = 0;
  EXPECT_THROW(tc::BudgetPlanner{b}, std::invalid_argument);
}

TEST(TeamBudgetPlanner, CountedTimeCoversBothHalvesKickoffsAndGoals)
{
  const auto p = config().budget;
  tc::BudgetPlanner planner(p);
  tc::GameInput start;  // INITIAL of the first half, full clock
  start.secs_remaining = 600;
  // Per half: 600 s + one kick-off + goals_per_half kick-offs after goals.
  const double half = p.half_s + p.kickoff_s * (1 + p.goals_per_half);
  EXPECT_DOUBLE_EQ(planner.counted_time_to_come(start), 2 * half);
  // Half-way through the second half: the clock left and half the goals.
  EXPECT_DOUBLE_EQ(planner.counted_time_to_come(playing(500, 300, false, 5)), 300 + p.goals_per_half / 2 * p.kickoff_s);
  // Half-time (FINISHED of the first half): the whole second half.
  tc::GameInput half_time = playing(500, 0, true, 5);
  half_time.state = 4;
  EXPECT_DOUBLE_EQ(planner.counted_time_to_come(half_time), half);
  // A play-off game plans the knockout as configured.
  auto q = p;
  q.overtime_halves = 2;
  q.overtime_half_s = 300;
  q.shootout_s = 200;
  tc::BudgetPlanner knockout(q);
  tc::GameInput po = start;
  po.playoff = true;
  const double extra = 300 + q.kickoff_s * (1 + q.goals_per_half * 0.5);
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po), 2 * half + 2 * extra + 200);
  po.game_phase = tc::kGamePhaseOvertime;
  po.first_half = false;
  po.secs_remaining = 0;
  po.state = 4;
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po), 200);
  po.game_phase = tc::kGamePhasePenaltyShoot;
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po), 200);
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po, 150), 50);  // the shoot-out's time runs down
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po, 300), 0);
  po.playoff = false;  // a shoot-out in a game planned without one: nothing planned for it
  EXPECT_DOUBLE_EQ(knockout.counted_time_to_come(po), 0);
}

TEST(TeamBudgetPlanner, ShareIsWhatIsLeftOverTheRobotsSending)
{
  const auto p = config().budget;
  tc::BudgetPlanner planner(p);
  // 2nd half, 300 s left: horizon 300 + 2 goals x 60 s = 420 s; 480 spendable -> team 1.143/s.
  planner.update(playing(540, 300, false, 5), 100.0);
  const double horizon = 300 + p.goals_per_half / 2 * p.kickoff_s;
  EXPECT_DOUBLE_EQ(planner.plan().horizon_s, horizon);
  EXPECT_EQ(planner.plan().spendable, 540 - p.reserve);
  const double five = 5 / ((540.0 - p.reserve) / horizon);
  EXPECT_DOUBLE_EQ(planner.plan().interval_s, five);
  // Two teammates penalized: the three others' share grows.
  planner.update(playing(540, 300, false, 3), 100.5);
  EXPECT_DOUBLE_EQ(planner.plan().interval_s, five * 3 / 5);
  EXPECT_DOUBLE_EQ(planner.plan().heartbeat_s, std::max(p.heartbeat_period_s, five * 3 / 5));

  planner.sent(100.5);
  const double three = five * 3 / 5;
  planner.update(playing(540, 300, false, 3), 100.5 + three - 0.4);  // the next packets come
  EXPECT_FALSE(planner.may_send(100.5 + three - 0.01, true));
  EXPECT_TRUE(planner.may_send(100.5 + three, true));
  EXPECT_DOUBLE_EQ(planner.next_send_s(100.5, true), 100.5 + three);
  // Nothing new: only the heartbeat.
  planner.update(playing(540, 300, false, 3), 100.5 + p.heartbeat_period_s - 0.4);
  EXPECT_FALSE(planner.may_send(100.5 + p.heartbeat_period_s - 0.01, false));
  EXPECT_TRUE(planner.may_send(100.5 + p.heartbeat_period_s, false));
}

TEST(TeamBudgetPlanner, PenalizedOrOutOfBudgetSendsNothingUncountedStatesSendFreely)
{
  const auto p = config().budget;
  tc::BudgetPlanner planner(p);
  // No GameController yet: practice, one message per uncounted_period_s.
  EXPECT_TRUE(planner.may_send(0, true));
  planner.sent(0);
  EXPECT_DOUBLE_EQ(planner.next_send_s(0, false), p.uncounted_period_s);

  auto in = playing(1000, 400, true, 5);
  in.own_penalized = true;
  planner.update(in, 10);
  EXPECT_EQ(planner.next_send_s(1000, true), std::numeric_limits<double>::infinity());
  in.state = 0;  // penalized in INITIAL too
  planner.update(in, 10);
  EXPECT_FALSE(planner.may_send(1000, true));

  in = playing(static_cast<uint16_t>(p.reserve), 400, true, 5);  // nothing above the reserve
  planner.update(in, 20);
  EXPECT_FALSE(planner.may_send(1000, true));
  EXPECT_FALSE(planner.may_send(1000, false));

  in.state = 4;  // FINISHED: not counted, the reserve does not matter
  planner.update(in, 30);
  EXPECT_TRUE(planner.may_send(31, false));
  in.state = 1;  // READY counts again
  planner.update(in, 31);
  EXPECT_FALSE(planner.may_send(40, true));
}

TEST(TeamBudgetPlanner, WithoutFreshPacketsInACountedStateOnlyHeartbeats)
{
  const auto p = config().budget;
  tc::BudgetPlanner fresh(p), stale(p);
  fresh.update(playing(1000, 400, true, 5), 0);
  stale.update(playing(1000, 400, true, 5), 0);
  fresh.sent(0);
  stale.sent(0);
  const double iv = fresh.plan().interval_s;
  ASSERT_LT(iv, p.heartbeat_period_s);
  ASSERT_GT(iv, p.gc_timeout_s);
  fresh.update(playing(1000, 400, true, 5), iv - 0.5);
  EXPECT_TRUE(fresh.may_send(iv, true));
  EXPECT_FALSE(stale.may_send(iv, true));  // last packet older than gc_timeout_s: heartbeat only
  EXPECT_TRUE(stale.may_send(stale.plan().heartbeat_s, true));
}

namespace {

// `min_share_s`: the slowest interval the budget allows a robot (a long play-off game); 0: the
// heartbeat period.
void expect_legal_game(const test::TeamGameResult& r, const tc::BudgetParams& p, const char* what,
                       bool spends_all = true, double min_share_s = 0)
{
  SCOPED_TRACE(what);
  EXPECT_EQ(r.over_budget, 0) << "messages sent with the budget at 0";
  EXPECT_GE(r.lowest_budget, p.reserve) << "the reserve was spent";
  EXPECT_GE(r.budget_end, p.reserve);
  // The plan spends the budget, not hoards it: less than a twelfth of it is left above the reserve.
  if (spends_all) {
    EXPECT_LE(r.budget_end, p.reserve + 100) << "budget left unused";
  }
  EXPECT_GT(r.penalties, 0);
  for (size_t i = 0; i < r.robots.size(); ++i) {
    const auto& rb = r.robots[i];
    EXPECT_EQ(rb.sent_known_penalized, 0) << "robot " << i;
    EXPECT_EQ(rb.sent_penalized_settled, 0) << "robot " << i;
    // At least one message per heartbeat period (+ a lost packet's delay) while able to play.
    EXPECT_LE(rb.max_active_gap_s, std::max(p.heartbeat_period_s, min_share_s) + 1.0) << "robot " << i;
    EXPECT_GT(rb.counted, 0) << "robot " << i;
  }
}

}  // namespace

TEST(TeamBudgetGame, FiveRobotsTwentyMinutesStayInsideTheBudget)
{
  const auto p = config().budget;
  for (uint64_t seed : {1u, 2u, 3u}) {
    test::TeamGameScript s;
    s.robots = 5;
    s.seed = seed;
    const auto r = test::run_team_game(p, s);
    expect_legal_game(r, p, ("5 robots, seed " + std::to_string(seed)).c_str());
    EXPECT_GT(r.counted_s, 1200);  // both halves on the clock plus kick-offs
  }
}

TEST(TeamBudgetGame, SevenRobotsManyGoalsAndPenaltiesStayInsideTheBudget)
{
  const auto p = config().budget;
  for (uint64_t seed : {4u, 5u, 6u}) {
    test::TeamGameScript s;
    s.robots = 7;
    s.seed = seed;
    s.goals_first_half = 4;  // as many as planned for
    s.goals_second_half = 4;
    s.penalties_per_min = 3;
    s.packet_loss = 0.2;
    expect_legal_game(test::run_team_game(p, s), p, ("7 robots, seed " + std::to_string(seed)).c_str());
  }
}

TEST(TeamBudgetGame, MoreGoalsThanPlannedEatTheSlackNotTheBudget)
{
  // Twice the goals the plan expects (more counted time than estimated): the re-plan on every
  // packet slows everyone down; the team stays inside the budget and the reserve.
  const auto p = config().budget;
  test::TeamGameScript s;
  s.robots = 7;
  s.goals_first_half = 8;
  s.goals_second_half = 8;
  const auto r = test::run_team_game(p, s);
  EXPECT_EQ(r.over_budget, 0);
  EXPECT_GE(r.lowest_budget, p.reserve);
}

TEST(TeamBudgetGame, PlayoffWithAddedTimeOvertimeAndShootout)
{
  // A competition with extra halves and a counted shoot-out (the worst case the planner can be
  // configured for), a minute of added time in the second half (+60 messages).
  auto p = config().budget;
  p.overtime_halves = 2;
  p.overtime_half_s = 300;
  p.shootout_s = 400;
  for (int robots : {5, 7}) {
    test::TeamGameScript s;
    s.robots = robots;
    s.seed = 10 + static_cast<uint64_t>(robots);
    s.playoff = true;
    s.draw = true;
    s.added_minute = true;
    s.shootout_s = 400;
    const auto r = test::run_team_game(p, s);
    // 7 robots over 53 counted minutes get less than one message per heartbeat period each:
    // their share of the budget at the start is the floor.
    tc::BudgetPlanner at_start(p);
    tc::GameInput start;
    start.secs_remaining = 600;
    start.playoff = true;
    const double share_s = robots * at_start.counted_time_to_come(start) / (s.budget - p.reserve);
    expect_legal_game(r, p, ("play-off, " + std::to_string(robots) + " robots").c_str(), true, share_s);
    EXPECT_GT(r.counted_s, 1200 + 600 + 400);
  }
}
