#include <gtest/gtest.h>

#include <thread>

#include "hal_nao/lola_bridge.hpp"
#include "hal_nao/safety.hpp"
#include "hal_nao/triple_buffer.hpp"
#include "services/runtime/params.hpp"

using namespace naostack::lola;

namespace {

constexpr uint64_t kCycle = 12'000'000;

// The robot's safety sequence (config/hal_nao.yaml safety.*): hold after 3 frames, sit down after
// 1 s over 2 s, stiffness 0.3 holding and 0.6 sitting down, red eyes; the cases below assert these.
SafetyConfig config()
{
  namespace rt = naostack::runtime;
  return bridge_table().read(rt::Params::load(rt::config_dir() / "hal_nao.yaml")).safety;
}

JointTargets command(float pos, float stiffness)
{
  JointTargets t;
  t.position_rad.fill(pos);
  t.stiffness.fill(stiffness);
  return t;
}

std::array<float, kJointCount> measured(float v)
{
  std::array<float, kJointCount> m;
  m.fill(v);
  return m;
}

}  // namespace

TEST(Safety, StartsHoldingTheMeasuredPositionsAtLowStiffness)
{
  Safety s(config());
  ActuatorCommand out;
  EXPECT_EQ(s.step(1 * kCycle, measured(0.2f), nullptr, out), SafetyState::Holding);
  EXPECT_FLOAT_EQ(out.position_rad[HeadYaw], 0.2f);
  EXPECT_FLOAT_EQ(out.stiffness[LKneePitch], 0.3f);
}

TEST(Safety, FreshCommandIsSentAndRepeatedForHoldAfterCycles)
{
  Safety s(config());
  ActuatorCommand out;
  const auto c = command(0.5f, 0.8f);
  uint64_t t = kCycle;
  EXPECT_EQ(s.step(t, measured(0.0f), &c, out), SafetyState::Commanded);
  EXPECT_FLOAT_EQ(out.position_rad[RHand], 0.5f);
  EXPECT_FLOAT_EQ(out.stiffness[RHand], 0.8f);
  for (int i = 0; i < 3; ++i) {
    t += kCycle;
    EXPECT_EQ(s.step(t, measured(0.4f), nullptr, out), SafetyState::Commanded) << i;
    EXPECT_FLOAT_EQ(out.position_rad[RHand], 0.5f);
  }
  // The fourth frame without a command: hold what is measured now, at low stiffness.
  t += kCycle;
  EXPECT_EQ(s.step(t, measured(0.45f), nullptr, out), SafetyState::Holding);
  EXPECT_FLOAT_EQ(out.position_rad[RHand], 0.45f);
  EXPECT_FLOAT_EQ(out.stiffness[RHand], 0.3f);
  // Holding keeps the latched pose even when the joints sag.
  t += kCycle;
  s.step(t, measured(0.1f), nullptr, out);
  EXPECT_FLOAT_EQ(out.position_rad[RHand], 0.45f);
}

TEST(Safety, SitsDownOverTheConfiguredTimeThenGoesLimpWithRedEyes)
{
  Safety s(config());
  ActuatorCommand out;
  const auto c = command(0.0f, 1.0f);
  uint64_t t = kCycle;
  s.step(t, measured(0.0f), &c, out);
  const uint64_t last_command = t;
  // Until sit_after_s after the last command: holding.
  while (t < last_command + 990'000'000ull) {
    t += kCycle;
    ASSERT_NE(s.step(t, measured(0.0f), nullptr, out), SafetyState::SittingDown);
  }
  while (t < last_command + 1'000'000'000ull) t += kCycle;
  EXPECT_EQ(s.step(t, measured(0.0f), nullptr, out), SafetyState::SittingDown);
  const uint64_t sit_start = t;
  EXPECT_NEAR(out.position_rad[LKneePitch], 0.0f, 1e-3);
  EXPECT_FLOAT_EQ(out.stiffness[LKneePitch], 0.6f);
  EXPECT_FLOAT_EQ(out.l_eye[0], 1.0f);  // red
  EXPECT_FLOAT_EQ(out.l_eye[8], 0.0f);  // green
  // Halfway: halfway between the held pose and the sitting pose (cosine ramp).
  s.step(sit_start + 1'000'000'000ull, measured(0.0f), nullptr, out);
  EXPECT_NEAR(out.position_rad[LKneePitch], config().sit_pose[LKneePitch] / 2, 1e-3);
  s.step(sit_start + 1'990'000'000ull, measured(0.0f), nullptr, out);
  EXPECT_NEAR(out.position_rad[LKneePitch], config().sit_pose[LKneePitch], 1e-2);
  EXPECT_EQ(s.step(sit_start + 2'000'000'000ull, measured(1.0f), nullptr, out), SafetyState::Limp);
  EXPECT_FLOAT_EQ(out.stiffness[LKneePitch], 0.0f);
  EXPECT_FLOAT_EQ(out.r_eye[7], 1.0f);
  EXPECT_FLOAT_EQ(out.r_eye[16], 0.0f);  // blue
}

TEST(Safety, FreshCommandResumesFromLimp)
{
  Safety s(config());
  ActuatorCommand out;
  s.step(kCycle, measured(0.0f), nullptr, out);
  s.step(kCycle + 1'100'000'000ull, measured(0.0f), nullptr, out);
  EXPECT_EQ(s.step(kCycle + 3'200'000'000ull, measured(0.0f), nullptr, out), SafetyState::Limp);
  const auto c = command(0.3f, 0.7f);
  EXPECT_EQ(s.step(kCycle + 3'212'000'000ull, measured(0.0f), &c, out), SafetyState::Commanded);
  EXPECT_FLOAT_EQ(out.stiffness[0], 0.7f);
}

TEST(Safety, ResetAfterReconnectNeverReplaysTheStaleCommand)
{
  Safety s(config());
  ActuatorCommand out;
  const auto c = command(0.9f, 1.0f);
  s.step(kCycle, measured(0.0f), &c, out);
  s.step(2 * kCycle, measured(0.0f), nullptr, out);
  EXPECT_EQ(s.state(), SafetyState::Commanded);
  s.reset();  // LoLA reconnected
  EXPECT_EQ(s.step(3 * kCycle, measured(0.2f), nullptr, out), SafetyState::Holding);
  EXPECT_FLOAT_EQ(out.position_rad[0], 0.2f);
  EXPECT_FLOAT_EQ(out.stiffness[0], 0.3f);
}

TEST(Safety, RejectsNonFiniteAndOutOfRangeCommands)
{
  auto c = command(0.0f, 0.5f);
  EXPECT_TRUE(valid(c));
  c.position_rad[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(valid(c));
  c = command(0.0f, 1.5f);
  EXPECT_FALSE(valid(c));
}

TEST(TripleBuffer, ReaderSeesOnlyNewValuesAndTheNewest)
{
  TripleBuffer<int> b;
  int v = 0;
  EXPECT_FALSE(b.read(v));
  b.write(1);
  b.write(2);
  ASSERT_TRUE(b.read(v));
  EXPECT_EQ(v, 2);
  EXPECT_FALSE(b.read(v));
  b.write(3);
  b.discard();
  EXPECT_FALSE(b.read(v));
}

TEST(TripleBuffer, ConcurrentWriterNeverTearsAValue)
{
  struct Pair {
    uint64_t a, b;
  };
  TripleBuffer<Pair> buf;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (uint64_t i = 1; i <= 200000; ++i) buf.write({i, ~i});
    done = true;
  });
  Pair p{};
  uint64_t last = 0, reads = 0;
  while (true) {
    const bool finished = done.load();
    if (buf.read(p)) {
      ASSERT_EQ(p.b, ~p.a) << "torn value";
      ASSERT_GE(p.a, last) << "went back in time";
      last = p.a;
      ++reads;
    } else if (finished) {
      break;
    }
  }
  EXPECT_EQ(last, 200000u) << "the last value written is read";
  writer.join();
  EXPECT_GT(reads, 0u);
}

TEST(LatencyHistogram, PercentilesOverallAndPerWindow)
{
  LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.add(10'500);  // 10.5 us -> bin 10 (upper edge 11 us)
  h.add(2'000'000);                            // one 2 ms outlier
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 11.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 11.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 2001.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 2000.0);
  LatencyHistogram::Window w;
  double p50 = 0, p99 = 0;
  h.window_percentiles(w, p50, p99);
  EXPECT_DOUBLE_EQ(p50, 11.0);
  for (int i = 0; i < 10; ++i) h.add(50'000);  // the next window: only 50 us samples
  h.window_percentiles(w, p50, p99);
  EXPECT_DOUBLE_EQ(p50, 51.0);
  EXPECT_DOUBLE_EQ(p99, 51.0);
  h.window_percentiles(w, p50, p99);
  EXPECT_DOUBLE_EQ(p50, 0.0) << "empty window";
  h.add(20'000'000);  // beyond 10 ms: the overflow bin reports the max
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 20000.0);
}
