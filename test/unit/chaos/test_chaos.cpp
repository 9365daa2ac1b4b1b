// The chaos runner's schedule and its checks (tools/chaos/chaos.hpp), without a stack.
#include <gtest/gtest.h>

#include <set>

#include "tools/chaos/chaos.hpp"

using namespace naostack::chaos;

namespace {

ScheduleOptions options(uint32_t seed)
{
  ScheduleOptions o;
  o.seed = seed;
  o.duration_s = 600;
  o.kill_targets = {"hal_nao", "logger", "perception"};
  return o;
}

const Check& named(const std::vector<Check>& cs, const std::string& n)
{
  for (const auto& c : cs)
    if (c.name == n) return c;
  throw std::runtime_error("no check " + n);
}

Fault fault(double at, const std::string& kind, const std::string& target, double arg, double end,
            const std::string& warning = "")
{
  Fault f;
  f.at_s = at;
  f.kind = kind;
  f.target = target;
  f.arg = arg;
  f.end_s = end;
  f.expect_warning = warning;
  return f;
}

// A run where nothing went wrong: one fault of a kind that must warn, and its warning.
Observations clean()
{
  Observations o;
  o.duration_s = 100;
  o.faults.push_back(fault(20, "camera_stall", "both", 3000, 23, "camera"));
  o.warnings.push_back({"camera", 21.0, 24.0, ""});
  o.log_files.push_back({"a.nlog", 100, 0, 0, false, "", ""});
  o.records_in_files = 100;
  return o;
}

bool all_ok(const std::vector<Check>& cs)
{
  for (const auto& c : cs)
    if (!c.ok) return false;
  return true;
}

}  // namespace

TEST(ChaosSchedule, SameSeedSameScheduleEveryKindBeforeAnyTwiceOneAtATime)
{
  const auto a = make_schedule(options(7));
  const auto b = make_schedule(options(7));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].target, b[i].target);
    EXPECT_DOUBLE_EQ(a[i].at_s, b[i].at_s);
    EXPECT_DOUBLE_EQ(a[i].arg, b[i].arg);
  }
  const auto kinds = all_kinds();
  const size_t rotation = kinds.size() + 2;  // kill three times
  ASSERT_GE(a.size(), rotation);
  std::set<std::string> first;
  int kills = 0;
  for (size_t i = 0; i < rotation; ++i) {
    first.insert(a[i].kind);
    kills += a[i].kind == "kill";
  }
  EXPECT_EQ(first.size(), kinds.size()) << "the first rotation has every kind";
  EXPECT_EQ(kills, 3);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a[i].end_s, a[i].at_s);
    if (i) {
      EXPECT_GT(a[i].at_s, a[i - 1].end_s) << "faults overlap at " << i;
    }
    EXPECT_LE(a[i].end_s, 600 - 30) << "a fault too close to the end to clear";
  }
  EXPECT_GE(a.front().at_s, 15.0);
  const auto c = make_schedule(options(8));
  bool differs = c.size() != a.size();
  for (size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].kind != c[i].kind || a[i].at_s != c[i].at_s;
  EXPECT_TRUE(differs) << "another seed, another schedule";
}

TEST(ChaosSchedule, OnlyTheKindsAskedForAndNoKillWithoutTargets)
{
  auto o = options(3);
  o.kinds = {"lola_stall", "kill"};
  o.kill_targets.clear();
  const auto s = make_schedule(o);
  ASSERT_FALSE(s.empty());
  for (const auto& f : s) {
    EXPECT_EQ(f.kind, "lola_stall");
    EXPECT_EQ(f.expect_warning, "no_sensors");
    EXPECT_GE(f.arg, 2500);  // longer than sensors_timeout_s plus a health period
  }
}

TEST(ChaosChecks, ACleanRunPasses)
{
  const auto cs = evaluate(clean());
  for (const auto& c : cs) EXPECT_TRUE(c.ok) << c.name << ": " << c.detail;
}

TEST(ChaosChecks, AMissedLolaReplyCountsOnlyOutsideLolaFaults)
{
  auto o = clean();
  o.faults.push_back(fault(40, "lola_stall", "", 3000, 43, "no_sensors"));
  o.warnings.push_back({"no_sensors", 41, 44, ""});
  o.missed_replies = {{42.0, 3}, {44.5, 1}};  // during the stall, and within its grace
  o.missed_total = 4;
  EXPECT_TRUE(all_ok(evaluate(o)));
  o.missed_replies.push_back({70.0, 2});
  const auto& c = named(evaluate(o), "lola_missed_replies_outside_faults");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.detail.find("2 at 70"), std::string::npos) << c.detail;
}

TEST(ChaosChecks, AKilledServiceMustBeReadyWithinTwoSeconds)
{
  auto o = clean();
  o.kills.push_back({50, "perception", 1.4});
  EXPECT_TRUE(named(evaluate(o), "ready_again_after_kill").ok);
  o.kills.push_back({60, "logger", 2.6});
  EXPECT_FALSE(named(evaluate(o), "ready_again_after_kill").ok);
  o.kills.back().ready_again_s = -1;
  const auto& c = named(evaluate(o), "ready_again_after_kill");
  EXPECT_NE(c.detail.find("never ready again"), std::string::npos) << c.detail;
}

TEST(ChaosChecks, RssGrowthCountsOnlyAfterTheFirstMinuteOfAProcess)
{
  auto o = clean();
  ProcessSeries p{"perception", 42, 0, {}, {}};
  for (int t = 0; t <= 100; ++t) p.rss_mb.push_back({t, t < 60 ? 50.0 + t : 110.0 + (t - 60) * 0.1});
  o.processes.push_back(p);
  EXPECT_TRUE(named(evaluate(o), "rss_growth_after_first_minute").ok) << "60 MB while starting, 4 MB after";
  o.processes[0].rss_mb.push_back({101, 116.0});
  EXPECT_FALSE(named(evaluate(o), "rss_growth_after_first_minute").ok);
}

TEST(ChaosChecks, LostLogRecordsAndCutFilesFailUnlessTheLoggerWasKilled)
{
  auto o = clean();
  o.log_files.push_back({"b.nlog", 10, 300, 0, true, "", ""});  // cut at a kill: allowed
  EXPECT_TRUE(named(evaluate(o), "log_records_lost").ok);
  o.log_files.push_back({"c.nlog", 10, 300, 0, false, "", ""});
  EXPECT_FALSE(named(evaluate(o), "log_records_lost").ok);
  o.log_files.pop_back();
  o.records_dropped = 5;
  EXPECT_FALSE(named(evaluate(o), "log_records_lost").ok);
  o.records_dropped = 0;
  o.log_files.clear();
  EXPECT_FALSE(named(evaluate(o), "log_records_lost").ok) << "no log at all is no pass";
}

TEST(ChaosChecks, WarningsMustComeFromAFaultAndClearAfterIt)
{
  auto o = clean();
  o.warnings.push_back({"frame_rate_low", 60, 61, ""});  // no fault near it: a false alarm
  EXPECT_FALSE(named(evaluate(o), "warnings_clear_after_their_fault").ok);
  o = clean();
  o.warnings[0].cleared_s = 40;  // 17 s after the stall ended
  EXPECT_FALSE(named(evaluate(o), "warnings_clear_after_their_fault").ok);
  o.warnings[0].cleared_s = -1;  // never cleared
  EXPECT_FALSE(named(evaluate(o), "warnings_clear_after_their_fault").ok);
  o = clean();
  o.warnings.push_back({"restarts", 22, 80, ""});  // counts over 60 s: allowed that long
  EXPECT_TRUE(named(evaluate(o), "warnings_clear_after_their_fault").ok);
}

TEST(ChaosChecks, AStandingWarningOfTheLayoutIsLeftOutAndNoOther)
{
  auto o = clean();
  o.warnings.push_back({"insecure", 0.5, -1, ""});
  EXPECT_FALSE(named(evaluate(o), "warnings_clear_after_their_fault").ok) << "a warning with no fault";
  o.standing_warnings["insecure"] = "two hosts without DDS Security";
  const auto& c = named(evaluate(o), "warnings_clear_after_their_fault");
  EXPECT_TRUE(c.ok) << c.detail;
  EXPECT_NE(c.detail.find("1 of the layout left out"), std::string::npos) << c.detail;
  o.warnings.push_back({"lost_frames", 50.0, 52.0, ""});
  EXPECT_FALSE(named(evaluate(o), "warnings_clear_after_their_fault").ok) << "only the standing one is left out";
  EXPECT_NE(report_json(o, evaluate(o), 1).find("\"standing_warnings\":{\"insecure\""), std::string::npos);
}

TEST(ChaosChecks, AFaultThatMustWarnAndDidNotFails)
{
  auto o = clean();
  o.warnings.clear();
  const auto& c = named(evaluate(o), "warning_while_fault_lasts");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.detail.find("raised no 'camera'"), std::string::npos) << c.detail;
}

TEST(ChaosChecks, AJoiningRobotMustShowOnTheMonitorAndGoOffline)
{
  auto o = clean();
  o.faults.push_back(fault(40, "robot_join", "chaos2", 20, 60));
  EXPECT_FALSE(named(evaluate(o), "robot_join_and_leave_on_the_monitor").ok) << "never seen";
  for (int t = 40; t <= 90; ++t) o.monitor_online["chaos2"].push_back({t, t >= 45 && t <= 62});
  EXPECT_TRUE(named(evaluate(o), "robot_join_and_leave_on_the_monitor").ok);
  for (auto& s : o.monitor_online["chaos2"]) s.second = s.first >= 45;
  EXPECT_FALSE(named(evaluate(o), "robot_join_and_leave_on_the_monitor").ok) << "never offline";
}

TEST(ChaosChecks, ALinkDropMustShowTheRobotOfflineAndOnlineSoonAfter)
{
  auto o = clean();
  o.robot = "chaos1";
  o.faults.push_back(fault(40, "link_drop", "robot-laptop", 10, 50));
  EXPECT_FALSE(named(evaluate(o), "link_drop_on_the_monitor").ok) << "nothing seen on the monitor";
  // Online but for 43..52 s: offline 3 s after the drop, back 2 s after the link.
  for (int t = 30; t <= 90; ++t) o.monitor_online["chaos1"].push_back({t, t < 43 || t > 52});
  const auto& ok = named(evaluate(o), "link_drop_on_the_monitor");
  EXPECT_TRUE(ok.ok) << ok.detail;
  EXPECT_NE(ok.detail.find("3.000 s"), std::string::npos) << ok.detail;
  // The monitor never noticed the drop (its data came another way than over the link).
  for (auto& s : o.monitor_online["chaos1"]) s.second = true;
  const auto& unseen = named(evaluate(o), "link_drop_on_the_monitor");
  EXPECT_FALSE(unseen.ok);
  EXPECT_NE(unseen.detail.find("never showed chaos1 offline"), std::string::npos) << unseen.detail;
  // Back only 20 s after the link: over the limit.
  for (auto& s : o.monitor_online["chaos1"]) s.second = s.first < 43 || s.first >= 70;
  const auto& late = named(evaluate(o), "link_drop_on_the_monitor");
  EXPECT_FALSE(late.ok);
  EXPECT_NE(late.detail.find("online only after 20.000 s"), std::string::npos) << late.detail;
}

TEST(ChaosReport, IsOneJsonObjectWithTheChecks)
{
  const auto o = clean();
  const auto cs = evaluate(o);
  const std::string j = report_json(o, cs, 5);
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_NE(j.find("\"ok\":true"), std::string::npos);
  EXPECT_NE(j.find("\"seed\":5"), std::string::npos);
  EXPECT_NE(j.find("\"name\":\"warning_while_fault_lasts\""), std::string::npos);
  EXPECT_NE(j.find("\"kind\":\"camera_stall\""), std::string::npos);
}
