// RoboCupGameControlData (GameController -> robots, UDP 3838) and RoboCupGameControlReturnData
// (robot -> GameController, UDP 3939): parser, encoder and return packet, plain C++, no DDS.
//
// Layouts follow the published RoboCupGameControlData.h byte for byte (packed, little-endian):
//   version 18 (SPL 2024/2025, RoboCup-SPL/GameController3): 118 bytes,
//     RobotInfo {penalty, secsTillUnpenalised} = 2 B, TeamInfo = 50 B.
//   version 20 (2026 format): 158 bytes, competitionPhase replaced by `stopped`,
//     RobotInfo gains `cautions` = 3 B, TeamInfo = 70 B.
//   return data "RGrt" version 4: 32 bytes.
// The version a robot accepts is configuration (DESIGN.md §6): a packet of another version is
// rejected and counted, never half-parsed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace naostack::gamecontroller {

inline constexpr uint16_t kDataPort = 3838;
inline constexpr uint16_t kReturnPort = 3939;
inline constexpr int kMaxPlayers = 20;
inline constexpr uint8_t kReturnVersion = 4;
inline constexpr size_t kReturnSize = 32;

// Values of RoboCupGameControlData.h that the bridge itself interprets.
inline constexpr uint8_t kStateInitial = 0;
inline constexpr uint8_t kStateReady = 1;
inline constexpr uint8_t kStateSet = 2;
inline constexpr uint8_t kStatePlaying = 3;
inline constexpr uint8_t kStateFinished = 4;
inline constexpr uint8_t kStateStandby = 5;  // version 18
inline constexpr uint8_t kPenaltyNone = 0;
inline constexpr uint8_t kPenaltySubstituteV18 = 14;
inline constexpr uint8_t kPenaltySubstituteV20 = 13;

struct RobotInfo {
  uint8_t penalty = 0;
  uint8_t secs_till_unpenalised = 0;
  uint8_t cautions = 0;  // version 20 only
};

struct TeamInfo {
  uint8_t team_number = 0;
  uint8_t field_player_colour = 0;
  uint8_t goalkeeper_colour = 0;
  uint8_t goalkeeper = 0;
  uint8_t score = 0;
  uint8_t penalty_shot = 0;
  uint16_t single_shots = 0;
  uint16_t message_budget = 0;
  std::array<RobotInfo, kMaxPlayers> players{};
};

struct ControlData {
  uint8_t version = 18;
  uint8_t packet_number = 0;
  uint8_t players_per_team = 0;
  uint8_t competition_phase = 0;  // version 18 only
  uint8_t competition_type = 0;
  uint8_t stopped = 0;  // version 20 only
  uint8_t game_phase = 0;
  uint8_t state = 0;
  uint8_t set_play = 0;
  uint8_t first_half = 0;
  uint8_t kicking_team = 0;
  int16_t secs_remaining = 0;
  int16_t secondary_time = 0;
  std::array<TeamInfo, 2> teams{};

  // Index of `team` in teams, or -1.
  int team_index(uint8_t team) const
  {
    if (teams[0].team_number == team) return 0;
    if (teams[1].team_number == team) return 1;
    return -1;
  }
};

// Byte layout of one supported version.
struct Layout {
  uint8_t version;
  size_t size;             // whole packet
  size_t robot_info_size;  // 2 (v18) or 3 (v20)
  size_t team_info_size;
  bool has_competition_phase;
  bool has_stopped;
};

// The layout of `version`, or nullptr when the bridge does not know it.
const Layout* layout_for(uint8_t version);
// Byte size of a packet of `version` (0 when unknown).
size_t packet_size(uint8_t version);

enum class ParseError { none, size, header, version, team };
const char* to_string(ParseError e);

struct ParseResult {
  ParseError error = ParseError::none;
  ControlData data;
  std::string message;  // why it was rejected, naming the field, empty when accepted
  bool ok() const { return error == ParseError::none; }
};

// Parses one datagram. Accepts only header "RGme", the configured `version`, exactly that
// version's size, and a packet in which one of the two teams is `team` (team 0 accepts any
// team: only for tools that watch every game). Never reads beyond `len`.
ParseResult parse(const uint8_t* data, size_t len, uint8_t version, uint8_t team);

// Writes `d` in the layout of d.version; returns the number of bytes (0 for an unknown version
// or a buffer that is too small). For tools and the fuzz target's round trip.
size_t encode(const ControlData& d, uint8_t* out, size_t capacity);

// RoboCupGameControlReturnData version 4.
struct ReturnData {
  uint8_t player_number = 0;  // 1-based
  uint8_t team_number = 0;
  uint8_t fallen = 0;                        // 1 fallen, 0 can play
  std::array<float, 3> pose{0.f, 0.f, 0.f};  // field frame: x, y in mm, theta in rad
  float ball_age_s = -1.f;                   // -1: ball never seen
  std::array<float, 2> ball{0.f, 0.f};       // robot-relative, mm
};
std::array<uint8_t, kReturnSize> encode_return(const ReturnData& r);
// Parses a return packet (for tests and a GameController stand-in); nullopt when malformed.
std::optional<ReturnData> parse_return(const uint8_t* data, size_t len);

// Penalties per robot per game, for the monitor's match protocol (§5.2 "a protocol is
// hand-written ... statistics"). A penalty is counted when a player goes from no penalty to a
// penalty (substitutions are not fouls and are not counted). A new game starts when the team
// numbers change or the game returns to INITIAL in the first half.
class PenaltyCounter {
public:
  // Feeds one accepted packet; returns true when it started a new game (counts were reset).
  bool update(const ControlData& d);
  // Penalties of `player` (0-based index) of teams[team] in the current game.
  uint16_t count(int team, int player) const { return counts_[team][player]; }
  uint32_t games() const { return games_; }
  void reset();

private:
  std::array<std::array<uint16_t, kMaxPlayers>, 2> counts_{};
  std::array<std::array<uint8_t, kMaxPlayers>, 2> last_penalty_{};
  std::array<uint8_t, 2> team_numbers_{0, 0};
  uint8_t last_state_ = 0xff;
  uint8_t last_first_half_ = 0;
  bool have_last_ = false;
  uint32_t games_ = 0;
};

}  // namespace naostack::gamecontroller
