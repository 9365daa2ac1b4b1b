#include "services/team_comm/message.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace naostack::team_comm {

namespace {

// Byte offsets of version 1 (docs/team-messages.md).
constexpr size_t kOffVersion = 2;
constexpr size_t kOffTeam = 3;
constexpr size_t kOffPlayer = 4;
constexpr size_t kOffFlags = 5;
constexpr size_t kOffSequence = 6;
constexpr size_t kOffTime = 8;
constexpr size_t kOffPoseX = 12;
constexpr size_t kOffPoseY = 14;
constexpr size_t kOffPoseTheta = 16;
constexpr size_t kOffPoseQuality = 18;
constexpr size_t kOffBallX = 19;
constexpr size_t kOffBallY = 21;
constexpr size_t kOffBallAge = 23;
constexpr size_t kOffBattery = 25;
constexpr size_t kOffTemperature = 26;
constexpr size_t kOffTrouble = 27;
constexpr size_t kOffBuild = 29;
constexpr size_t kOffObstacleCount = 33;
static_assert(kOffObstacleCount + 1 == kFixedSize);

constexpr uint8_t kFlagGoalkeeper = 1;
constexpr uint8_t kFlagFallen = 2;
constexpr uint8_t kFlagPoseKnown = 4;
constexpr uint8_t kFlagBallSeen = 8;
constexpr uint8_t kFlagsKnown = kFlagGoalkeeper | kFlagFallen | kFlagPoseKnown | kFlagBallSeen;

constexpr double kThetaScale = 32768.0 / std::numbers::pi;  // i16 units per radian

void put16(uint8_t* p, uint16_t v)
{
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t* p, uint32_t v)
{
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint16_t get16(const uint8_t* p)
{
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
uint32_t get32(const uint8_t* p)
{
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}

// Rounds `v` into lo..hi; NaN is 0 (clamped into the range). No float-to-int conversion of an
// unrepresentable value, ever (that would be UB).
long quantise(double v, long lo, long hi)
{
  if (std::isnan(v)) v = 0;
  const double r = std::round(v);
  if (r <= static_cast<double>(lo)) return lo;
  if (r >= static_cast<double>(hi)) return hi;
  return static_cast<long>(r);
}
void put_i16(uint8_t* p, double v)
{
  put16(p, static_cast<uint16_t>(static_cast<int16_t>(quantise(v, -32768, 32767))));
}
int16_t get_i16(const uint8_t* p)
{
  return static_cast<int16_t>(get16(p));
}
uint8_t unit_u8(double v)  // 0..1 -> 0..255
{
  return static_cast<uint8_t>(quantise(v * 255.0, 0, 255));
}

// theta in [-pi, pi) as i16 (pi itself is -pi).
int16_t theta_i16(double theta)
{
  if (!std::isfinite(theta)) return 0;
  double w = std::remainder(theta, 2 * std::numbers::pi);  // [-pi, pi]
  long q = quantise(w * kThetaScale, -32768, 32768);
  if (q == 32768) q = -32768;
  return static_cast<int16_t>(q);
}

}  // namespace

const char* to_string(UnpackError e)
{
  switch (e) {
    case UnpackError::none:
      return "none";
    case UnpackError::short_packet:
      return "short_packet";
    case UnpackError::oversized:
      return "oversized";
    case UnpackError::header:
      return "header";
    case UnpackError::version:
      return "version";
    case UnpackError::foreign_team:
      return "foreign_team";
    case UnpackError::malformed:
      return "malformed";
  }
  return "?";
}

size_t packed_size(const TeamMessage& m)
{
  return kFixedSize + std::min<size_t>(m.obstacle_count, kMaxObstacles) * kObstacleSize;
}

size_t pack(const TeamMessage& m, uint8_t* out, size_t cap)
{
  const size_t size = packed_size(m);
  if (out == nullptr || cap < size) return 0;
  if (m.player < 1 || m.player > kMaxPlayerNumber) return 0;
  const bool pose_known = m.pose_known && std::isfinite(m.pose_x_mm) && std::isfinite(m.pose_y_mm) &&
                          std::isfinite(m.pose_theta_rad) && !std::isnan(m.pose_quality);
  uint8_t flags = 0;
  if (m.goalkeeper) flags |= kFlagGoalkeeper;
  if (m.fallen) flags |= kFlagFallen;
  if (pose_known) flags |= kFlagPoseKnown;
  if (m.ball_seen) flags |= kFlagBallSeen;

  std::fill(out, out + size, uint8_t{0});
  out[0] = kMagic0;
  out[1] = kMagic1;
  out[kOffVersion] = kVersion;
  out[kOffTeam] = m.team;
  out[kOffPlayer] = m.player;
  out[kOffFlags] = flags;
  put16(out + kOffSequence, m.sequence);
  put32(out + kOffTime, m.time_ms);
  if (pose_known) {
    put_i16(out + kOffPoseX, m.pose_x_mm);
    put_i16(out + kOffPoseY, m.pose_y_mm);
    put16(out + kOffPoseTheta, static_cast<uint16_t>(theta_i16(m.pose_theta_rad)));
    out[kOffPoseQuality] = unit_u8(m.pose_quality);
  }
  if (m.ball_seen) {
    put_i16(out + kOffBallX, m.ball_x_mm);
    put_i16(out + kOffBallY, m.ball_y_mm);
    put16(out + kOffBallAge, static_cast<uint16_t>(quantise(static_cast<double>(m.ball_age_s) * 100.0, 0, 65535)));
  }
  out[kOffBattery] = unit_u8(m.battery);
  out[kOffTemperature] = static_cast<uint8_t>(quantise(m.hottest_joint_c, 0, 255));
  put16(out + kOffTrouble, m.trouble);
  put32(out + kOffBuild, m.build_id);
  const size_t n = std::min<size_t>(m.obstacle_count, kMaxObstacles);
  out[kOffObstacleCount] = static_cast<uint8_t>(n);
  for (size_t i = 0; i < n; ++i) {
    uint8_t* o = out + kFixedSize + i * kObstacleSize;
    put_i16(o, m.obstacles[i].x_mm);
    put_i16(o + 2, m.obstacles[i].y_mm);
    o[4] = m.obstacles[i].sources & kObstacleSourceMask;
  }
  return size;
}

UnpackResult unpack(const uint8_t* data, size_t len, uint8_t own_team)
{
  UnpackResult r;
  auto reject = [&r](UnpackError e, std::string what) {
    r.error = e;
    r.what = std::move(what);
    return r;
  };
  if (len > kMaxPayload) {
    return reject(UnpackError::oversized,
                  std::to_string(len) + " bytes, more than the SPL's " + std::to_string(kMaxPayload));
  }
  if (data == nullptr || len < 2) return reject(UnpackError::short_packet, std::to_string(len) + " bytes: no header");
  if (data[0] != kMagic0 || data[1] != kMagic1) return reject(UnpackError::header, "magic is not \"NS\"");
  if (len < kIdentitySize) {
    return reject(UnpackError::short_packet, std::to_string(len) + " bytes: shorter than the identity (5 bytes)");
  }
  r.version = data[kOffVersion];
  r.team = data[kOffTeam];
  r.player = data[kOffPlayer];
  if (r.version != kVersion) {
    return reject(UnpackError::version, "version " + std::to_string(r.version) + " (this robot reads version " +
                                            std::to_string(kVersion) + ")");
  }
  if (r.team != own_team) {
    return reject(UnpackError::foreign_team,
                  "team " + std::to_string(r.team) + " (this robot is in team " + std::to_string(own_team) + ")");
  }
  if (r.player < 1 || r.player > kMaxPlayerNumber) {
    return reject(UnpackError::malformed,
                  "player: " + std::to_string(r.player) + " is not 1.." + std::to_string(kMaxPlayerNumber));
  }
  if (len < kFixedSize) {
    return reject(UnpackError::short_packet,
                  std::to_string(len) + " bytes: shorter than the fixed part (" + std::to_string(kFixedSize) + ")");
  }
  const uint8_t flags = data[kOffFlags];
  if (flags & ~kFlagsKnown) return reject(UnpackError::malformed, "flags: reserved bits set");
  const size_t n = data[kOffObstacleCount];
  if (n > kMaxObstacles) {
    return reject(UnpackError::malformed,
                  "obstacles.count: " + std::to_string(n) + " is more than " + std::to_string(kMaxObstacles));
  }
  const size_t want = kFixedSize + n * kObstacleSize;
  if (len < want) {
    return reject(UnpackError::short_packet,
                  std::to_string(len) + " bytes: " + std::to_string(n) + " obstacles need " + std::to_string(want));
  }
  if (len > want) {
    return reject(UnpackError::malformed,
                  std::to_string(len) + " bytes: " + std::to_string(n) + " obstacles make " + std::to_string(want));
  }
  TeamMessage& m = r.message;
  m.team = r.team;
  m.player = r.player;
  m.goalkeeper = flags & kFlagGoalkeeper;
  m.fallen = flags & kFlagFallen;
  m.pose_known = flags & kFlagPoseKnown;
  m.ball_seen = flags & kFlagBallSeen;
  m.sequence = get16(data + kOffSequence);
  m.time_ms = get32(data + kOffTime);
  if (m.pose_known) {
    m.pose_x_mm = get_i16(data + kOffPoseX);
    m.pose_y_mm = get_i16(data + kOffPoseY);
    m.pose_theta_rad = static_cast<float>(get_i16(data + kOffPoseTheta) / kThetaScale);
    m.pose_quality = static_cast<float>(data[kOffPoseQuality] / 255.0);
  } else if (get16(data + kOffPoseX) || get16(data + kOffPoseY) || get16(data + kOffPoseTheta) ||
             data[kOffPoseQuality]) {
    return reject(UnpackError::malformed, "pose: not known but not zero");
  }
  if (m.ball_seen) {
    m.ball_x_mm = get_i16(data + kOffBallX);
    m.ball_y_mm = get_i16(data + kOffBallY);
    m.ball_age_s = static_cast<float>(get16(data + kOffBallAge) / 100.0);
  } else if (get16(data + kOffBallX) || get16(data + kOffBallY) || get16(data + kOffBallAge)) {
    return reject(UnpackError::malformed, "ball: not seen but not zero");
  }
  m.battery = static_cast<float>(data[kOffBattery] / 255.0);
  m.hottest_joint_c = data[kOffTemperature];
  m.trouble = get16(data + kOffTrouble);
  m.build_id = get32(data + kOffBuild);
  m.obstacle_count = static_cast<uint8_t>(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* o = data + kFixedSize + i * kObstacleSize;
    if (o[4] & ~kObstacleSourceMask) {
      return reject(UnpackError::malformed, "obstacles[" + std::to_string(i) + "].sources: unknown bits set");
    }
    m.obstacles[i] = {static_cast<float>(get_i16(o)), static_cast<float>(get_i16(o + 2)), o[4]};
  }
  return r;
}

uint32_t build_id_of(const std::string& version)
{
  uint32_t h = 2166136261u;
  for (const unsigned char c : version) {
    h ^= c;
    h *= 16777619u;
  }
  return h;
}

void set_nearest_obstacles(TeamMessage& m, std::span<const TeamObstacle> all)
{
  std::array<TeamObstacle, kMaxObstacles> best{};
  std::array<double, kMaxObstacles> dist{};
  size_t n = 0;
  for (const auto& o : all) {
    double d = std::hypot(static_cast<double>(o.x_mm), static_cast<double>(o.y_mm));
    if (std::isnan(d)) continue;  // an obstacle without a position is not one to report
    // Insertion into the sorted list of the nearest so far.
    size_t at = n;
    while (at > 0 && dist[at - 1] > d) --at;
    if (at >= kMaxObstacles) continue;
    const size_t last = std::min(n, kMaxObstacles - 1);
    for (size_t k = last; k > at; --k) {
      best[k] = best[k - 1];
      dist[k] = dist[k - 1];
    }
    best[at] = o;
    dist[at] = d;
    n = std::min(n + 1, kMaxObstacles);
  }
  m.obstacles = best;
  m.obstacle_count = static_cast<uint8_t>(n);
}

}  // namespace naostack::team_comm
