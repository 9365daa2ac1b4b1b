// CI's chaos run (issue 20): the whole sim stack and the monitor for 3 minutes while faults
// arrive on a seeded schedule (naostack-chaos). Fails on a missed LoLA reply outside LoLA's own
// faults, a killed service not ready again within 2 s, RSS growth over 5 MB after a process's
// first minute, a lost log record (but the last block of a killed logger), a warning that stays
// after its fault or one without a fault, and a fault that must warn and did not. As root (CI) the
// robot and the monitor are two network namespaces, and the link between them is dropped too:
// the monitor must show the robot offline, and online again soon after.
#include <gtest/gtest.h>
#include <unistd.h>

#include <iostream>
#include <set>

#include "test/integration/monitor/mini_json.hpp"
#include "test/support/netns.hpp"
#include "test/support/process.hpp"

using naostack::test::Process;
using naostack::test::TempDir;
using naostack::testing::Json;

TEST(ChaosRun, ThreeMinutesOfFaultsWhileTheStackRuns)
{
  TempDir tmp("naostack-chaos-test");
  const std::string report = (tmp / "report.json").string();
  Process chaos({naostack::test::bin("naostack-chaos"), "--seconds", "180", "--seed", "7", "--domain",
                 std::to_string(naostack::test::domain()), "--monitor-port",
                 std::to_string(naostack::test::free_port()), "--work-dir", (tmp / "work").string(), "--report",
                 report},
                {}, naostack::test::Stdio{true});
  const int rc = chaos.wait(std::chrono::seconds(420));
  ASSERT_EQ(rc, 0) << chaos.out();
  const Json r = Json::parse(naostack::test::read_file(report));
  for (const auto& c : r["checks"].arr) {
    std::cout << "chaos: " << (c["ok"].b ? "ok   " : "FAIL ") << c["name"].str << ": " << c["detail"].str << "\n";
    EXPECT_TRUE(c["ok"].b) << c["name"].str << ": " << c["detail"].str;
  }
  EXPECT_TRUE(r["ok"].b);
  EXPECT_EQ(r["checks"].arr.size(), 9u);
  std::string notes;
  for (const auto& n : r["notes"].arr) notes += n.str + "\n";
  std::cout << "chaos notes:\n" << notes;
  // Two hosts wherever namespaces can be made: as root with iproute2 (CI) they must be.
  const bool two_hosts_here = ::geteuid() == 0 && !naostack::test::ip_tool().empty();
  if (two_hosts_here) {
    EXPECT_NE(notes.find("two hosts:"), std::string::npos) << notes;
  }

  // The faults really came: every kind of the schedule, and what each must cause was seen.
  std::set<std::string> kinds;
  for (const auto& f : r["faults"].arr) kinds.insert(f["kind"].str);
  for (const char* k : {"kill", "lola_drop", "lola_stall", "lola_malformed", "lola_truncated", "camera_stall",
                        "disk_full", "robot_join"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " in the schedule of seed 7";
  if (two_hosts_here) {
    EXPECT_TRUE(kinds.count("link_drop")) << "no link_drop in the schedule of seed 7";
  }
  std::set<std::string> warned;
  for (const auto& w : r["warnings"].arr) warned.insert(w["name"].str);
  for (const char* w : {"no_sensors", "camera", "logger"}) EXPECT_TRUE(warned.count(w)) << "no " << w << " warning";
  EXPECT_GE(r["restarts"].arr.size(), 1u);
  for (const auto& k : r["restarts"].arr) {
    EXPECT_GT(k["ready_again_s"].num, 0) << k["process"].str;
    EXPECT_LE(k["ready_again_s"].num, 2.0) << k["process"].str;
  }
  EXPECT_GT(r["lola"]["frames"].num, 180 * 60) << "LoLA at about 83 Hz for 3 minutes";
  EXPECT_GT(r["logger"]["records_in_files"].num, 10000);
  EXPECT_EQ(r["logger"]["records_dropped"].num, 0);
  EXPECT_FALSE(r["monitor_staleness"]["chaos1"].is_null()) << "the monitor never showed the robot";
  EXPECT_LT(r["monitor_staleness"]["chaos1"]["p50_age_s"].num, 1.5);
  EXPECT_GE(r["processes"].arr.size(), 10u);
}
