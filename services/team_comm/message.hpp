// The SPL team message of naostack (issue 18), plain C++ without DDS: what a robot tells its
// teammates over the field network, packed into at most 128 bytes (SPL rules: UDP broadcast to
// port 10000 + team number, at most 128 bytes of payload; an oversized message costs the team its
// score). Byte layout, version rule and units: docs/team-messages.md.
//
// Fixed point, little-endian, a header of magic "NS" + version first. Bytes 0..4 (magic, version,
// team, player) keep their place in every version, so a receiver can name the sender of a message
// it cannot read. pack() clamps every value to its encodable range (NaN pose: "unknown"); unpack()
// accepts exactly one version and never reads beyond the length it is given.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace naostack::team_comm {

inline constexpr uint8_t kMagic0 = 'N';
inline constexpr uint8_t kMagic1 = 'S';
inline constexpr uint8_t kVersion = 1;
inline constexpr size_t kMaxPayload = 128;   // SPL rules: at most 128 bytes per team message
inline constexpr int kMaxPlayerNumber = 20;  // RoboCupGameControlData MAX_NUM_PLAYERS
inline constexpr size_t kMaxObstacles = 6;
inline constexpr uint16_t kTeamPortBase = 10000;  // team messages go to port 10000 + team number

// Byte sizes of version 1 (docs/team-messages.md has the offsets).
inline constexpr size_t kIdentitySize = 5;  // magic, version, team, player: the same in every version
inline constexpr size_t kFixedSize = 34;    // everything up to and including the obstacle count
inline constexpr size_t kObstacleSize = 5;  // x_mm i16, y_mm i16, sources u8
inline constexpr size_t kMaxMessageSize = kFixedSize + kMaxObstacles * kObstacleSize;
static_assert(kMaxMessageSize <= kMaxPayload, "the fullest team message must fit the SPL's 128 bytes");

// Trouble bits of the health digest: the low 16 WARN_* bits of nao::RobotHealth.warnings
// (idl/nao.idl), the same values, so the node copies `warnings & 0xffff`.
namespace trouble {
inline constexpr uint16_t battery_low = 1;
inline constexpr uint16_t joint_hot = 2;
inline constexpr uint16_t frame_rate_low = 4;
inline constexpr uint16_t lost_frames = 8;  // LoLA frames lost
inline constexpr uint16_t cpu_hot = 16;
inline constexpr uint16_t logger = 32;
inline constexpr uint16_t fallen = 64;
inline constexpr uint16_t no_sensors = 128;  // no LoLA sensor frames (hal_nao down)
inline constexpr uint16_t restarts = 256;
inline constexpr uint16_t process_failed = 512;
inline constexpr uint16_t launcher_lost = 1024;
inline constexpr uint16_t camera = 2048;
inline constexpr uint16_t insecure = 4096;
inline constexpr uint16_t field_color = 8192;
}  // namespace trouble

// Source bits of an obstacle (nao::TrackedObstacle.sources: SOURCE_SONAR 1, VISION 2, BUMPER 4,
// ARM 8); other bits are malformed.
inline constexpr uint8_t kObstacleSourceMask = 0x0f;

struct TeamObstacle {
  float x_mm = 0;  // robot-relative, x forward, y left
  float y_mm = 0;
  uint8_t sources = 0;
};

struct TeamMessage {
  uint8_t team = 0;
  uint8_t player = 0;  // 1..kMaxPlayerNumber
  bool goalkeeper = false;
  bool fallen = false;
  uint16_t sequence = 0;    // +1 per message sent, wraps: the receiver counts gaps as losses
  uint32_t time_ms = 0;     // sender's monotonic clock (wraps after 49 days); ages are measured on receipt
  bool pose_known = false;  // false: pose and quality are not sent (zeros on the wire)
  float pose_x_mm = 0;      // field frame (0, 0 centre, +x towards the opponent goal)
  float pose_y_mm = 0;
  float pose_theta_rad = 0;
  float pose_quality = 0;  // 0..1
  bool ball_seen = false;  // false: ball position and age are not sent (zeros on the wire)
  float ball_x_mm = 0;     // robot-relative
  float ball_y_mm = 0;
  float ball_age_s = 0;        // since the ball was last seen, 0..655.35 s in 10 ms (older: 655.35)
  float battery = 0;           // charge 0..1
  float hottest_joint_c = 0;   // 0..255 C
  uint16_t trouble = 0;        // trouble:: bits
  uint32_t build_id = 0;       // build_id_of(software version)
  uint8_t obstacle_count = 0;  // 0..kMaxObstacles, nearest first
  std::array<TeamObstacle, kMaxObstacles> obstacles{};
};

// The encodable ranges (pack clamps to these).
inline constexpr float kMaxCoordMm = 32767.f;
inline constexpr float kMaxBallAgeS = 655.35f;  // 0xffff: at least that old

// Bytes of `m` as pack() writes them (kFixedSize + 5 per obstacle).
size_t packed_size(const TeamMessage& m);

// Writes `m` into out[0..cap); returns the bytes written, 0 when `cap` is too small or the player
// number is not 1..kMaxPlayerNumber (a message without a valid sender must not go out). Values
// outside their range are clamped, NaNs are zero (NaN pose or quality: pose unknown), more than
// kMaxObstacles obstacles: the first kMaxObstacles. Never writes more than kMaxMessageSize.
size_t pack(const TeamMessage& m, uint8_t* out, size_t cap);

enum class UnpackError : uint8_t { none, short_packet, oversized, header, version, foreign_team, malformed };
inline constexpr size_t kUnpackErrors = 7;
const char* to_string(UnpackError e);

struct UnpackResult {
  UnpackError error = UnpackError::none;
  TeamMessage message;  // complete only when ok()
  std::string what;     // why it was rejected, naming the field; empty when accepted
  // The sender as far as bytes 0..4 tell (version and foreign_team drops name who it was): 0 unknown.
  uint8_t version = 0;
  uint8_t team = 0;
  uint8_t player = 0;
  bool ok() const { return error == UnpackError::none; }
};

// Reads one datagram of `len` bytes. Accepts magic "NS", version kVersion, team `own_team`, player
// 1..kMaxPlayerNumber, zero reserved flag bits, obstacle count <= kMaxObstacles, known obstacle
// source bits, and exactly the length those imply. Never reads data[len] or beyond.
UnpackResult unpack(const uint8_t* data, size_t len, uint8_t own_team);

// A 32-bit id of a build's version string (FNV-1a), for the health digest: teammates and the
// monitor see at once whether every robot runs the same build.
uint32_t build_id_of(const std::string& version);

// Fills m.obstacles with the (up to kMaxObstacles) nearest of `all` (robot-relative, mm).
void set_nearest_obstacles(TeamMessage& m, std::span<const TeamObstacle> all);

}  // namespace naostack::team_comm
