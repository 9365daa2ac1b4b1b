// Unit tests of the health library (services/health/health.hpp): nao/launcher_status folded into RobotHealth. No DDS, real files.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test/unit/health/health_test_support.hpp"

using namespace naostack::health;
using namespace naostack::health::test;

namespace {

constexpr uint64_t kS = 1000 * kMs;

struct Proc {
  std::string name;
  uint8_t state;
  uint32_t restarts;
};

nao::LauncherStatus launcher(const std::vector<Proc>& procs)
{
  nao::LauncherStatus s;
  s.robot("nao21");
  s.stack("robot");
  bool all = true;
  for (const auto& p : procs) {
    nao::ProcessStatus ps;
    ps.name(p.name);
    ps.state(p.state);
    ps.restarts(p.restarts);
    s.processes().push_back(ps);
    all = all && p.state == nao::PROCESS_READY;
  }
  s.all_ready(all);
  return s;
}

HealthConfig launcher_config(uint32_t restarts_max, double window_s)
{
  auto c = config();
  c.launcher.restarts_max = restarts_max;
  c.launcher.restarts_window_s = window_s;
  c.launcher.timeout_s = 3.0;
  return c;
}

// make() at t with a fresh sensor frame, so only launcher warnings can show.
nao::RobotHealth make_at(HealthAggregator& a, uint64_t t)
{
  a.on_sensors(frame(t), t);
  nao::RobotHealth h;
  a.make(h, t, 0);
  return h;
}

std::vector<std::string> not_ready(const nao::RobotHealth& h)
{
  std::vector<std::string> out;
  for (size_t i = 0; i < h.not_ready().size(); ++i) {
    out.push_back(h.not_ready()[i].to_string() + ":" + std::to_string(h.not_ready_states().at(i)));
  }
  return out;
}

}  // namespace

TEST(LauncherWatch, WithoutALauncherStatusNothingWarnsAndTheAgeIsNaN)
{
  HealthAggregator a(launcher_config(1, 60));
  const auto h = make_at(a, 100 * kS);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_TRUE(h.warning_names().empty());
  EXPECT_TRUE(std::isnan(h.launcher_age_s()));
  EXPECT_EQ(h.restarts(), 0u);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_FLOAT_EQ(h.restarts_window_s(), 60.f);
  EXPECT_TRUE(h.not_ready().empty());
  EXPECT_TRUE(h.not_ready_states().empty());
}

TEST(LauncherWatch, CountsRestartsWithinTheWindowWarnsAboveTheMaxAndAgesThemOut)
{
  HealthAggregator a(launcher_config(2, 60));
  const uint64_t t0 = 1000 * kS;
  // The first status is the baseline: when its 3 restarts happened is not known.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_READY, 3}}), t0);
  auto h = make_at(a, t0);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_NEAR(h.launcher_age_s(), 0.0, 1e-6);

  // perception crashes at 10, 20 and 30 s: in backoff right after each crash.
  for (uint32_t i = 1; i <= 3; ++i) {
    a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_BACKOFF, 3 + i}}),
                         t0 + i * 10 * kS);
    h = make_at(a, t0 + i * 10 * kS + 500 * kMs);
    EXPECT_EQ(h.restarts(), 3 + i);
    EXPECT_EQ(h.restarts_window(), i);
    EXPECT_NEAR(h.launcher_age_s(), 0.5, 1e-3);
    EXPECT_EQ(not_ready(h), std::vector<std::string>{"perception:3"});
    if (i <= 2) {
      EXPECT_EQ(h.warnings(), 0u) << "restart " << i << " is within the allowed 2";
    }
  }
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
  ASSERT_EQ(h.warning_names().size(), 1u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "restarts");

  // perception is back and stays up; the launcher keeps reporting every second.
  uint64_t t = t0 + 30 * kS;
  auto steady = launcher({{"motion", nao::PROCESS_READY, 0}, {"perception", nao::PROCESS_READY, 6}});
  auto run_until = [&](uint64_t end) {
    while (t + kS <= end) {
      t += kS;
      a.on_launcher_status(steady, t);
    }
    return make_at(a, end);
  };
  h = run_until(t0 + 69 * kS);  // the crash at 10 s is 59 s old: still 3
  EXPECT_EQ(h.restarts_window(), 3u);
  EXPECT_TRUE(h.not_ready().empty());
  h = run_until(t0 + 71 * kS);  // 10 s crash gone, 20 and 30 s left: 2, no warning
  EXPECT_EQ(h.restarts_window(), 2u);
  EXPECT_EQ(h.warnings(), 0u);
  h = run_until(t0 + 91 * kS);
  EXPECT_EQ(h.restarts_window(), 0u);
  EXPECT_EQ(h.restarts(), 6u) << "the total since the launcher started stays";
}

TEST(LauncherWatch, AFailedProcessWarnsAndEveryProcessNotReadyIsNamedWithItsState)
{
  HealthAggregator a(launcher_config(10, 60));
  const uint64_t t0 = 50 * kS;
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_READY, 0},
                                 {"perception", nao::PROCESS_READY, 4},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0);
  auto h = make_at(a, t0);
  // An optional entry not in this build is not ready, but not a failure.
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"gamecontroller:5"});
  EXPECT_EQ(h.warnings(), 0u);

  // perception reaches the restart limit: FAILED, not restarted again.
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_STARTING, 1},
                                 {"perception", nao::PROCESS_FAILED, 5},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0 + kS);
  h = make_at(a, t0 + kS + 100 * kMs);
  EXPECT_EQ(h.warnings(), nao::WARN_PROCESS_FAILED);
  ASSERT_EQ(h.warning_names().size(), 1u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "process_failed");
  EXPECT_EQ(not_ready(h), (std::vector<std::string>{"hal:1", "perception:4", "gamecontroller:5"}));
  EXPECT_EQ(h.restarts(), 6u);
  EXPECT_EQ(h.restarts_window(), 2u);

  // Restarted by hand (a new launcher run would reset the counters; this one keeps them).
  a.on_launcher_status(launcher({{"hal", nao::PROCESS_READY, 1},
                                 {"perception", nao::PROCESS_READY, 5},
                                 {"gamecontroller", nao::PROCESS_MISSING, 0}}),
                       t0 + 2 * kS);
  h = make_at(a, t0 + 2 * kS);
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"gamecontroller:5"});
}

TEST(LauncherWatch, ALauncherStartingAgainWithCountersAtZeroCountsNoNegativeRestarts)
{
  HealthAggregator a(launcher_config(3, 60));
  const uint64_t t0 = 10 * kS;
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 2}, {"perception", nao::PROCESS_READY, 4}}), t0);
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 2}, {"perception", nao::PROCESS_READY, 5}}), t0 + kS);
  auto h = make_at(a, t0 + kS);
  EXPECT_EQ(h.restarts(), 7u);
  EXPECT_EQ(h.restarts_window(), 1u);

  // The launcher was restarted: its counters begin at 0 again.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_STARTING, 0}, {"perception", nao::PROCESS_STARTING, 0}}),
                       t0 + 3 * kS);
  h = make_at(a, t0 + 3 * kS);
  EXPECT_EQ(h.restarts(), 0u);
  EXPECT_EQ(h.restarts_window(), 1u) << "neither a negative count nor an unsigned wrap-around";
  EXPECT_EQ(h.warnings(), 0u);
  EXPECT_EQ(not_ready(h), (std::vector<std::string>{"motion:1", "perception:1"}));

  // What the new launcher counts from 0 are new restarts; a process it adds is counted too.
  a.on_launcher_status(launcher({{"motion", nao::PROCESS_READY, 0},
                                 {"perception", nao::PROCESS_BACKOFF, 2},
                                 {"logger", nao::PROCESS_READY, 1}}),
                       t0 + 4 * kS);
  h = make_at(a, t0 + 4 * kS);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 4u);
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
}

TEST(LauncherWatch, ALauncherStartingAgainIsToldByItsStatusNumberEvenWhenACounterGrewPastTheOld)
{
  HealthAggregator a(launcher_config(10, 60));
  const uint64_t t0 = 10 * kS;
  auto numbered = [](nao::LauncherStatus s, uint32_t seq) {
    s.header().seq(seq);
    return s;
  };
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 1}}), 40), t0);
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 1}}), 41), t0 + kS);
  // A new launcher run (numbering from 1 again) whose perception has already restarted twice:
  // 2 is above the old counter 1, yet both restarts are new.
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 2}}), 3), t0 + 2 * kS);
  auto h = make_at(a, t0 + 2 * kS);
  EXPECT_EQ(h.restarts(), 2u);
  EXPECT_EQ(h.restarts_window(), 2u);
  // The same run goes on: only growth counts.
  a.on_launcher_status(numbered(launcher({{"perception", nao::PROCESS_READY, 3}}), 4), t0 + 3 * kS);
  h = make_at(a, t0 + 3 * kS);
  EXPECT_EQ(h.restarts_window(), 3u);
}

TEST(LauncherWatch, AStaleLauncherIsLostItsProcessStatesUnknownItsRestartsKept)
{
  HealthAggregator a(launcher_config(1, 60));
  const uint64_t t0 = 10 * kS;
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_BACKOFF, 1}}), t0);
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_BACKOFF, 2}}), t0 + kS);
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_FAILED, 3}}), t0 + 2 * kS);
  auto h = make_at(a, t0 + 4 * kS);  // 2 s after the last status, timeout 3 s: still fresh
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS | nao::WARN_PROCESS_FAILED);
  EXPECT_EQ(not_ready(h), std::vector<std::string>{"perception:4"});

  h = make_at(a, t0 + 5 * kS + 500 * kMs);  // 3.5 s of silence
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS | nao::WARN_LAUNCHER_LOST);
  ASSERT_EQ(h.warning_names().size(), 2u);
  EXPECT_EQ(h.warning_names()[0].to_string(), "restarts");
  EXPECT_EQ(h.warning_names()[1].to_string(), "launcher_lost");
  EXPECT_TRUE(h.not_ready().empty()) << "what the launcher said 3.5 s ago is not known now";
  EXPECT_NEAR(h.launcher_age_s(), 3.5, 1e-3);
  EXPECT_EQ(h.restarts(), 3u);
  EXPECT_EQ(h.restarts_window(), 2u);

  // It talks again.
  a.on_launcher_status(launcher({{"perception", nao::PROCESS_READY, 3}}), t0 + 6 * kS);
  h = make_at(a, t0 + 6 * kS);
  EXPECT_EQ(h.warnings(), nao::WARN_RESTARTS);
  h = make_at(a, t0 + 72 * kS);  // long after: the restarts aged out, the launcher silent again
  EXPECT_EQ(h.warnings(), nao::WARN_LAUNCHER_LOST);
  EXPECT_EQ(h.restarts_window(), 0u);
}

TEST(LauncherWatch, CountsEveryRestartBeyondItsSampleBound)
{
  LauncherWatch w({0, 3600, 3});
  uint64_t t = kS;
  w.update(launcher({{"perception", nao::PROCESS_READY, 0}}), t);
  for (uint32_t i = 1; i <= 400; ++i) w.update(launcher({{"perception", nao::PROCESS_BACKOFF, i}}), t += kS);
  EXPECT_EQ(w.restarts_in_window(t), 400u);
  EXPECT_EQ(w.restarts(), 400u);
  nao::RobotHealth h;
  EXPECT_EQ(w.fill(h, t), nao::WARN_RESTARTS);
  EXPECT_EQ(h.restarts_window(), 400u);
}

TEST(LauncherWatch, RejectsANonPositiveWindowOrTimeout)
{
  EXPECT_THROW(LauncherWatch({1, 0, 3}), std::invalid_argument);
  EXPECT_THROW(LauncherWatch({1, 60, -1}), std::invalid_argument);
  auto c = config();
  c.launcher.restarts_window_s = NAN;
  EXPECT_THROW(HealthAggregator{c}, std::invalid_argument);
}
