// The team message's wire format (docs/team-messages.md): every field at its limits through pack
// and unpack, the byte layout checked against hand-written offsets, every reject reason, and the
// tracker's loss counting across the sequence number's wrap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "services/team_comm/message.hpp"
#include "services/team_comm/tracker.hpp"

namespace tc = naostack::team_comm;

namespace {

constexpr uint8_t kTeam = 42;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The fullest message: every flag, every obstacle, extreme values.
tc::TeamMessage full()
{
  tc::TeamMessage m;
  m.team = kTeam;
  m.player = 20;
  m.goalkeeper = true;
  m.fallen = true;
  m.sequence = 65535;
  m.time_ms = 0xfffffffe;
  m.pose_known = true;
  m.pose_x_mm = 32767;
  m.pose_y_mm = -32768;
  m.pose_theta_rad = -static_cast<float>(std::numbers::pi);
  m.pose_quality = 1;
  m.ball_seen = true;
  m.ball_x_mm = -32768;
  m.ball_y_mm = 32767;
  m.ball_age_s = 655.35f;
  m.battery = 1;
  m.hottest_joint_c = 255;
  m.trouble = 0xffff;
  m.build_id = 0xdeadbeef;
  m.obstacle_count = tc::kMaxObstacles;
  for (size_t i = 0; i < tc::kMaxObstacles; ++i) {
    m.obstacles[i] = {i % 2 ? 32767.f : -32768.f, static_cast<float>(100 * i), static_cast<uint8_t>(i % 16)};
  }
  return m;
}

std::vector<uint8_t> packed(const tc::TeamMessage& m)
{
  std::vector<uint8_t> b(tc::kMaxPayload);
  const size_t n = tc::pack(m, b.data(), b.size());
  b.resize(n);
  return b;
}

tc::TeamMessage round_trip(const tc::TeamMessage& m)
{
  const auto b = packed(m);
  EXPECT_FALSE(b.empty());
  const auto r = tc::unpack(b.data(), b.size(), m.team);
  EXPECT_TRUE(r.ok()) << r.what;
  return r.message;
}

// A message of `player`, sent `time_ms` into the sender's clock (1 s per sequence step unless given).
tc::TeamMessage simple(uint8_t player = 3, uint16_t seq = 0, int64_t time_ms = -1)
{
  tc::TeamMessage m;
  m.team = kTeam;
  m.player = player;
  m.sequence = seq;
  m.time_ms = static_cast<uint32_t>(time_ms >= 0 ? time_ms : 1000 * static_cast<int64_t>(seq));
  return m;
}

}  // namespace

TEST(TeamMessageFormat, FullestMessageIs64BytesAndWithinTheSpl128)
{
  static_assert(tc::kMaxMessageSize == 64);
  const auto b = packed(full());
  EXPECT_EQ(b.size(), tc::kMaxMessageSize);
  EXPECT_LE(b.size(), tc::kMaxPayload);
  // More obstacles than fit are cut to the maximum: still 64 bytes.
  auto m = full();
  m.obstacle_count = 200;
  EXPECT_EQ(packed(m).size(), tc::kMaxMessageSize);
  EXPECT_EQ(packed(simple()).size(), tc::kFixedSize);
}

TEST(TeamMessageFormat, EveryFieldAtItsLimitsComesBack)
{
  const auto in = full();
  const auto out = round_trip(in);
  EXPECT_EQ(out.team, kTeam);
  EXPECT_EQ(out.player, 20);
  EXPECT_TRUE(out.goalkeeper);
  EXPECT_TRUE(out.fallen);
  EXPECT_EQ(out.sequence, 65535);
  EXPECT_EQ(out.time_ms, 0xfffffffeu);
  EXPECT_TRUE(out.pose_known);
  EXPECT_EQ(out.pose_x_mm, 32767);
  EXPECT_EQ(out.pose_y_mm, -32768);
  EXPECT_NEAR(out.pose_theta_rad, -std::numbers::pi, 1e-6);
  EXPECT_FLOAT_EQ(out.pose_quality, 1);
  EXPECT_TRUE(out.ball_seen);
  EXPECT_EQ(out.ball_x_mm, -32768);
  EXPECT_EQ(out.ball_y_mm, 32767);
  EXPECT_NEAR(out.ball_age_s, 655.35, 1e-3);
  EXPECT_FLOAT_EQ(out.battery, 1);
  EXPECT_EQ(out.hottest_joint_c, 255);
  EXPECT_EQ(out.trouble, 0xffff);
  EXPECT_EQ(out.build_id, 0xdeadbeefu);
  ASSERT_EQ(out.obstacle_count, tc::kMaxObstacles);
  for (size_t i = 0; i < tc::kMaxObstacles; ++i) {
    EXPECT_EQ(out.obstacles[i].x_mm, in.obstacles[i].x_mm) << i;
    EXPECT_EQ(out.obstacles[i].y_mm, in.obstacles[i].y_mm) << i;
    EXPECT_EQ(out.obstacles[i].sources, in.obstacles[i].sources) << i;
  }

  // The other ends: zeros, player 1, no flags.
  tc::TeamMessage lo = simple(1, 0);
  lo.pose_known = true;
  lo.pose_theta_rad = static_cast<float>(std::numbers::pi * 32767 / 32768);
  lo.ball_seen = true;
  const auto o = round_trip(lo);
  EXPECT_EQ(o.player, 1);
  EXPECT_FALSE(o.goalkeeper || o.fallen);
  EXPECT_NEAR(o.pose_theta_rad, std::numbers::pi * 32767 / 32768, 1e-6);
  EXPECT_EQ(o.pose_quality, 0);
  EXPECT_EQ(o.ball_age_s, 0);
  EXPECT_EQ(o.obstacle_count, 0);
}

TEST(TeamMessageFormat, ResolutionIsOneMillimetreTenMillisecondsAndA255th)
{
  tc::TeamMessage m = simple();
  m.pose_known = true;
  m.pose_x_mm = 1234.4f;
  m.pose_y_mm = -4500.6f;
  m.pose_theta_rad = 1.0f;
  m.pose_quality = 0.5f;
  m.ball_seen = true;
  m.ball_x_mm = 812.5f;  // rounds half away from zero
  m.ball_y_mm = -3.2f;
  m.ball_age_s = 1.234f;
  m.battery = 0.25f;
  m.hottest_joint_c = 61.6f;
  const auto o = round_trip(m);
  EXPECT_EQ(o.pose_x_mm, 1234);
  EXPECT_EQ(o.pose_y_mm, -4501);
  EXPECT_NEAR(o.pose_theta_rad, 1.0, std::numbers::pi / 32768);
  EXPECT_NEAR(o.pose_quality, 0.5, 0.5 / 255 + 1e-6);
  EXPECT_EQ(o.ball_x_mm, 813);
  EXPECT_EQ(o.ball_y_mm, -3);
  EXPECT_NEAR(o.ball_age_s, 1.23, 1e-4);
  EXPECT_NEAR(o.battery, 0.25, 0.5 / 255);
  EXPECT_EQ(o.hottest_joint_c, 62);
}

TEST(TeamMessageFormat, BytesSitAtTheDocumentedOffsetsLittleEndian)
{
  tc::TeamMessage m = simple(7, 0x1234);
  m.goalkeeper = true;
  m.ball_seen = true;
  m.time_ms = 0x0a0b0c0d;
  m.pose_known = true;
  m.pose_x_mm = -2;  // 0xfffe
  m.pose_y_mm = 0x0102;
  m.pose_theta_rad = static_cast<float>(std::numbers::pi / 2);  // 16384 = 0x4000
  m.pose_quality = 1;
  m.ball_x_mm = 0x0304;
  m.ball_y_mm = 0x0506;
  m.ball_age_s = 2.5f;  // 250 = 0x00fa
  m.battery = 1;
  m.hottest_joint_c = 70;
  m.trouble = tc::trouble::camera | tc::trouble::no_sensors;  // 0x0880
  m.build_id = 0x11223344;
  m.obstacle_count = 1;
  m.obstacles[0] = {-300, 0x0708, 3};
  const auto b = packed(m);
  const std::vector<uint8_t> want = {
      'N',  'S',  1,    kTeam, 7, 0x0d,  // magic, version, team, player, flags: goalkeeper 1 | pose 4 | ball 8
      0x34, 0x12,                        // sequence
      0x0d, 0x0c, 0x0b, 0x0a,            // time_ms
      0xfe, 0xff, 0x02, 0x01,            // pose x, y
      0x00, 0x40, 0xff,                  // theta, quality
      0x04, 0x03, 0x06, 0x05,            // ball x, y
      0xfa, 0x00,                        // ball age
      0xff, 70,                          // battery, hottest joint
      0x80, 0x08,                        // trouble
      0x44, 0x33, 0x22, 0x11,            // build id
      1,                                 // obstacle count
      0xd4, 0xfe, 0x08, 0x07,  3,        // obstacle 0: x -300, y, sources
  };
  EXPECT_EQ(b, want);
}

TEST(TeamMessageFormat, OutOfRangeValuesAreClampedAndNaNPoseIsUnknown)
{
  tc::TeamMessage m = simple();
  m.pose_known = true;
  m.pose_x_mm = 1e9f;
  m.pose_y_mm = -std::numeric_limits<float>::infinity();
  m.pose_theta_rad = 7.0f;  // wraps to 7 - 2 pi
  m.pose_quality = 3;
  m.ball_seen = true;
  m.ball_x_mm = kNaN;
  m.ball_y_mm = -1e30f;
  m.ball_age_s = 1e6f;
  m.battery = -0.5f;
  m.hottest_joint_c = 400;
  m.obstacle_count = 1;
  m.obstacles[0] = {kNaN, 5e5f, 0xff};
  // Infinite y is not a pose: the pose is sent as unknown.
  auto o = round_trip(m);
  EXPECT_FALSE(o.pose_known);
  EXPECT_EQ(o.pose_x_mm, 0);
  m.pose_y_mm = -1e9f;
  o = round_trip(m);
  EXPECT_TRUE(o.pose_known);
  EXPECT_EQ(o.pose_x_mm, 32767);
  EXPECT_EQ(o.pose_y_mm, -32768);
  EXPECT_NEAR(o.pose_theta_rad, 7.0 - 2 * std::numbers::pi, 1e-4);
  EXPECT_FLOAT_EQ(o.pose_quality, 1);
  EXPECT_EQ(o.ball_x_mm, 0);
  EXPECT_EQ(o.ball_y_mm, -32768);
  EXPECT_NEAR(o.ball_age_s, tc::kMaxBallAgeS, 1e-3);
  EXPECT_EQ(o.battery, 0);
  EXPECT_EQ(o.hottest_joint_c, 255);
  EXPECT_EQ(o.obstacles[0].x_mm, 0);
  EXPECT_EQ(o.obstacles[0].y_mm, 32767);
  EXPECT_EQ(o.obstacles[0].sources, 0x0f);  // only the known source bits

  for (int which = 0; which < 3; ++which) {
    tc::TeamMessage n = m;
    (which == 0 ? n.pose_x_mm : which == 1 ? n.pose_theta_rad : n.pose_quality) = kNaN;
    EXPECT_FALSE(round_trip(n).pose_known) << which;
  }
}

TEST(TeamMessageFormat, PackRefusesAPlayerOutsideOneToTwentyAndASmallBuffer)
{
  uint8_t b[tc::kMaxPayload];
  EXPECT_EQ(tc::pack(simple(0), b, sizeof b), 0u);
  EXPECT_EQ(tc::pack(simple(21), b, sizeof b), 0u);
  EXPECT_EQ(tc::pack(simple(3), b, tc::kFixedSize - 1), 0u);
  EXPECT_EQ(tc::pack(simple(3), nullptr, sizeof b), 0u);
  EXPECT_EQ(tc::pack(simple(3), b, tc::kFixedSize), tc::kFixedSize);
}

TEST(TeamMessageUnpack, EveryRejectReasonNamesWhatIsWrong)
{
  const auto good = packed(full());
  auto reject = [](std::vector<uint8_t> b, uint8_t team = kTeam) { return tc::unpack(b.data(), b.size(), team); };
  ASSERT_TRUE(reject(good).ok());

  auto r = reject(std::vector<uint8_t>(129, 0));
  EXPECT_EQ(r.error, tc::UnpackError::oversized);
  EXPECT_NE(r.what.find("129 bytes"), std::string::npos) << r.what;

  EXPECT_EQ(reject({}).error, tc::UnpackError::short_packet);
  EXPECT_EQ(reject({'N'}).error, tc::UnpackError::short_packet);
  EXPECT_EQ(reject({'N', 'S', 1, kTeam}).error, tc::UnpackError::short_packet);
  r = reject(std::vector<uint8_t>(good.begin(), good.begin() + 20));
  EXPECT_EQ(r.error, tc::UnpackError::short_packet);
  EXPECT_NE(r.what.find("fixed part"), std::string::npos) << r.what;
  r = reject(std::vector<uint8_t>(good.begin(), good.end() - 1));
  EXPECT_EQ(r.error, tc::UnpackError::short_packet);
  EXPECT_NE(r.what.find("6 obstacles need 64"), std::string::npos) << r.what;

  auto b = good;
  b[1] = 'X';
  EXPECT_EQ(reject(b).error, tc::UnpackError::header);

  b = good;
  b[2] = 2;
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::version);
  EXPECT_EQ(r.version, 2);
  EXPECT_EQ(r.player, 20);  // bytes 0..4 are read in every version
  EXPECT_NE(r.what.find("version 2"), std::string::npos) << r.what;

  r = reject(good, kTeam + 1);
  EXPECT_EQ(r.error, tc::UnpackError::foreign_team);
  EXPECT_NE(r.what.find("team 42"), std::string::npos) << r.what;

  b = good;
  b[4] = 0;
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("player", 0), 0u) << r.what;
  b[4] = 21;
  EXPECT_EQ(reject(b).error, tc::UnpackError::malformed);

  b = good;
  b[5] |= 0x10;
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("flags", 0), 0u) << r.what;

  b = good;
  b[33] = 7;
  b.resize(34 + 7 * 5);
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("obstacles.count", 0), 0u) << r.what;

  b = good;
  b.push_back(0);
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_NE(r.what.find("65 bytes"), std::string::npos) << r.what;

  b = good;
  b[34 + 4 * 5 + 4] = 0x10;
  r = reject(b);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("obstacles[4].sources", 0), 0u) << r.what;

  auto plain = packed(simple());
  plain[12] = 1;  // pose x without "pose known"
  r = reject(plain);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("pose", 0), 0u) << r.what;
  plain = packed(simple());
  plain[24] = 1;  // ball age without "ball seen"
  r = reject(plain);
  EXPECT_EQ(r.error, tc::UnpackError::malformed);
  EXPECT_EQ(r.what.rfind("ball", 0), 0u) << r.what;
}

TEST(TeamMessageUnpack, NeverReadsPastTheLengthItIsGiven)
{
  // Each prefix of a valid message, copied into a buffer of exactly its size (ASan in the fuzz
  // build would see a read past it; here: every prefix is rejected, none is half-accepted).
  const auto good = packed(full());
  for (size_t n = 0; n < good.size(); ++n) {
    std::vector<uint8_t> prefix(good.begin(), good.begin() + static_cast<long>(n));
    const auto r = tc::unpack(prefix.data(), prefix.size(), kTeam);
    EXPECT_FALSE(r.ok()) << n;
    EXPECT_FALSE(r.what.empty()) << n;
  }
}

TEST(TeamMessageHelpers, NearestObstaclesAreKeptNearestFirst)
{
  std::vector<tc::TeamObstacle> all;
  for (int i = 10; i >= 1; --i) all.push_back({static_cast<float>(i * 300), 0, static_cast<uint8_t>(i % 16)});
  all.push_back({kNaN, 0, 1});
  tc::TeamMessage m = simple();
  tc::set_nearest_obstacles(m, all);
  ASSERT_EQ(m.obstacle_count, tc::kMaxObstacles);
  for (size_t i = 0; i < tc::kMaxObstacles; ++i) EXPECT_EQ(m.obstacles[i].x_mm, 300.f * (i + 1)) << i;
  tc::set_nearest_obstacles(m, std::span<const tc::TeamObstacle>(all.data() + 8, 2));
  EXPECT_EQ(m.obstacle_count, 2);
  EXPECT_EQ(m.obstacles[0].x_mm, 300);
}

TEST(TeamMessageHelpers, BuildIdIsStableAndTellsVersionsApart)
{
  EXPECT_EQ(tc::build_id_of("0.4.1-abc"), tc::build_id_of("0.4.1-abc"));
  EXPECT_NE(tc::build_id_of("0.4.1-abc"), tc::build_id_of("0.4.1-abd"));
  EXPECT_EQ(tc::build_id_of(""), 2166136261u);  // FNV-1a offset basis
}

// ---- TeammateTracker ------------------------------------------------------------------------

namespace {

void feed(tc::TeammateTracker& t, const tc::TeamMessage& m, double now)
{
  const auto b = packed(m);
  t.receive(b.data(), b.size(), now);
}

}  // namespace

TEST(TeammateTracker, CountsLossesFromSequenceGapsAcrossTheWrap)
{
  tc::TeammateTracker t(kTeam, 1);
  const int64_t t0 = 100000000;
  feed(t, simple(4, 65530, t0), 1.0);
  feed(t, simple(4, 65533, t0 + 3000), 2.0);  // 65531, 65532 lost
  feed(t, simple(4, 2, t0 + 8000), 3.0);      // 65534, 65535, 0, 1 lost across the wrap
  feed(t, simple(4, 3, t0 + 9000), 4.0);
  const auto& m = t.teammate(4);
  EXPECT_TRUE(m.known);
  EXPECT_EQ(m.received, 4u);
  EXPECT_EQ(m.lost, 6u);
  EXPECT_EQ(m.restarts, 0u);
  EXPECT_EQ(m.last.sequence, 3);
  EXPECT_NEAR(m.loss_ratio(), 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(t.age_s(4, 4.5), 0.5);
  EXPECT_LT(t.age_s(5, 4.5), 0);  // never heard
  EXPECT_FALSE(t.teammate(5).known);
  // The sender's clock wraps too (after 49 days): still a gap, not a restart.
  feed(t, simple(4, 10, 0xffffff00u), 5.0);
  feed(t, simple(4, 12, 0x00000100u), 6.0);
  EXPECT_EQ(t.teammate(4).lost, 6u + 1u);
}

TEST(TeammateTracker, LateDuplicateAndRestartedSendersAreNotLosses)
{
  tc::TeammateTracker t(kTeam, 1, 64);
  feed(t, simple(2, 10), 1.0);
  feed(t, simple(2, 12), 1.1);  // 11 counted lost ...
  feed(t, simple(2, 11), 1.2);  // ... and arrives late after all
  feed(t, simple(2, 12), 1.3);  // duplicate
  auto& m = t.teammate(2);
  EXPECT_EQ(m.lost, 0u);
  EXPECT_EQ(m.late, 1u);
  EXPECT_EQ(m.duplicates, 1u);
  EXPECT_EQ(m.received, 3u);
  EXPECT_EQ(m.last.sequence, 12);  // the late one is not the newest
  EXPECT_DOUBLE_EQ(m.last_rx_s, 1.1);

  // The node restarted: its counter begins at 0 again, its clock (since boot) runs on.
  feed(t, simple(2, 0, 13000), 2.0);
  EXPECT_EQ(t.teammate(2).restarts, 1u);
  EXPECT_EQ(t.teammate(2).late, 1u);
  EXPECT_EQ(t.teammate(2).last.sequence, 0);
  feed(t, simple(2, 1, 14000), 2.5);
  EXPECT_EQ(t.teammate(2).lost, 0u);
  // The robot rebooted after a long game: counter far ahead, clock near zero.
  feed(t, simple(2, 5000, 15000), 3.0);  // a gap of 4998 in one second: impossible, a restart
  EXPECT_EQ(t.teammate(2).restarts, 2u);
  feed(t, simple(2, 0, 500), 4.0);  // clock 14.5 s older: rebooted
  EXPECT_EQ(t.teammate(2).restarts, 3u);
  EXPECT_EQ(t.teammate(2).lost, 0u);
  EXPECT_EQ(t.teammate(2).last.sequence, 0);
}

TEST(TeammateTracker, DropsAreCountedPerReasonAndOwnEchoesAreNotTeammates)
{
  tc::TeammateTracker t(kTeam, 3);
  bool echo = false;
  auto own = packed(simple(3, 1));
  EXPECT_TRUE(t.receive(own.data(), own.size(), 1.0, &echo).ok());
  EXPECT_TRUE(echo);
  EXPECT_EQ(t.stats().own_echo, 1u);
  EXPECT_FALSE(t.teammate(3).known);

  auto foreign = simple(2);
  foreign.team = kTeam + 1;
  feed(t, foreign, 1.0);
  auto v2 = packed(simple(5));
  v2[2] = 2;
  t.receive(v2.data(), v2.size(), 1.0);
  const std::vector<uint8_t> big(200, 'N');
  t.receive(big.data(), big.size(), 1.0);
  t.receive(big.data(), 3, 1.0);  // "NNN": header
  t.receive(own.data(), 10, 1.0);
  auto bad = packed(simple(2));
  bad[5] = 0xff;
  t.receive(bad.data(), bad.size(), 1.0);
  feed(t, simple(2), 1.0);

  const auto& s = t.stats();
  EXPECT_EQ(s.count(tc::UnpackError::foreign_team), 1u);
  EXPECT_EQ(s.count(tc::UnpackError::version), 1u);
  EXPECT_EQ(s.count(tc::UnpackError::oversized), 1u);
  EXPECT_EQ(s.count(tc::UnpackError::header), 1u);
  EXPECT_EQ(s.count(tc::UnpackError::short_packet), 1u);
  EXPECT_EQ(s.count(tc::UnpackError::malformed), 1u);
  EXPECT_EQ(s.dropped(), 6u);
  EXPECT_EQ(s.accepted, 1u);
  EXPECT_EQ(t.other_version_player(), 5);
  EXPECT_EQ(t.other_version(), 2);

  // A replacement robot takes player 2's number: the tracker follows the new identity.
  t.set_identity(kTeam, 2);
  feed(t, simple(2, 1), 2.0);
  EXPECT_EQ(t.stats().own_echo, 2u);
}
