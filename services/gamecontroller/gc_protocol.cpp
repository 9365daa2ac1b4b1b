#include "services/gamecontroller/gc_protocol.hpp"

#include <cstring>

namespace naostack::gamecontroller {

namespace {

// header(4) version packetNumber playersPerTeam competitionPhase|competitionType
// competitionType|stopped gamePhase state setPlay firstHalf kickingTeam = 14 bytes,
// secsRemaining, secondaryTime (int16) = 18 bytes, then teams[2].
constexpr size_t kTeamsOffset = 18;
constexpr size_t kTeamFixed = 10;  // 6 x uint8 + 2 x uint16 before players[]

constexpr Layout kLayouts[] = {
    {18, kTeamsOffset + 2 * (kTeamFixed + kMaxPlayers * 2), 2, kTeamFixed + kMaxPlayers * 2, true, false},
    {20, kTeamsOffset + 2 * (kTeamFixed + kMaxPlayers * 3), 3, kTeamFixed + kMaxPlayers * 3, false, true},
};
static_assert(kLayouts[0].size == 118, "RoboCupGameControlData v18 is 118 bytes");
static_assert(kLayouts[1].size == 158, "RoboCupGameControlData v20 is 158 bytes");

uint16_t get_u16(const uint8_t* p)
{
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
void put_u16(uint8_t* p, uint16_t v)
{
  p[0] = static_cast<uint8_t>(v & 0xff);
  p[1] = static_cast<uint8_t>(v >> 8);
}
float get_f32(const uint8_t* p)
{
  uint32_t u = static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
               (static_cast<uint32_t>(p[3]) << 24);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put_f32(uint8_t* p, float f)
{
  uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(u >> (8 * i));
}

}  // namespace

const Layout* layout_for(uint8_t version)
{
  for (const auto& l : kLayouts) {
    if (l.version == version) return &l;
  }
  return nullptr;
}

size_t packet_size(uint8_t version)
{
  const auto* l = layout_for(version);
  return l ? l->size : 0;
}

const char* to_string(ParseError e)
{
  switch (e) {
    case ParseError::none:
      return "ok";
    case ParseError::size:
      return "size";
    case ParseError::header:
      return "header";
    case ParseError::version:
      return "version";
    case ParseError::team:
      return "team";
  }
  return "?";
}

ParseResult parse(const uint8_t* data, size_t len, uint8_t version, uint8_t team)
{
  ParseResult r;
  const Layout* l = layout_for(version);
  if (!l) {
    r.error = ParseError::version;
    r.message = "configured version " + std::to_string(version) + " is not supported (18, 20)";
    return r;
  }
  // Header and version first, so a packet of another version is reported as such even though
  // its size differs too.
  if (len < 5) {
    r.error = ParseError::size;
    r.message = std::to_string(len) + " bytes: shorter than header and version";
    return r;
  }
  if (std::memcmp(data, "RGme", 4) != 0) {
    r.error = ParseError::header;
    r.message = "header is not \"RGme\"";
    return r;
  }
  if (data[4] != version) {
    r.error = ParseError::version;
    r.message = "version " + std::to_string(data[4]) + ", expected " + std::to_string(version);
    return r;
  }
  if (len != l->size) {
    r.error = ParseError::size;
    r.message = std::to_string(len) + " bytes, version " + std::to_string(version) + " has " + std::to_string(l->size);
    return r;
  }
  ControlData& d = r.data;
  d.version = data[4];
  d.packet_number = data[5];
  d.players_per_team = data[6];
  size_t o = 7;
  if (l->has_competition_phase) {
    d.competition_phase = data[o++];
    d.competition_type = data[o++];
  } else {
    d.competition_type = data[o++];
    d.stopped = data[o++];
  }
  d.game_phase = data[o++];
  d.state = data[o++];
  d.set_play = data[o++];
  d.first_half = data[o++];
  d.kicking_team = data[o++];
  d.secs_remaining = static_cast<int16_t>(get_u16(data + 14));
  d.secondary_time = static_cast<int16_t>(get_u16(data + 16));
  for (int t = 0; t < 2; ++t) {
    const uint8_t* p = data + kTeamsOffset + t * l->team_info_size;
    TeamInfo& ti = d.teams[t];
    ti.team_number = p[0];
    ti.field_player_colour = p[1];
    ti.goalkeeper_colour = p[2];
    ti.goalkeeper = p[3];
    ti.score = p[4];
    ti.penalty_shot = p[5];
    ti.single_shots = get_u16(p + 6);
    ti.message_budget = get_u16(p + 8);
    for (int i = 0; i < kMaxPlayers; ++i) {
      const uint8_t* q = p + kTeamFixed + i * l->robot_info_size;
      ti.players[i].penalty = q[0];
      ti.players[i].secs_till_unpenalised = q[1];
      ti.players[i].cautions = l->robot_info_size > 2 ? q[2] : 0;
    }
  }
  if (team != 0 && d.team_index(team) < 0) {
    r.error = ParseError::team;
    r.message = "teams " + std::to_string(d.teams[0].team_number) + " and " + std::to_string(d.teams[1].team_number) +
                ", this robot plays for team " + std::to_string(team);
    return r;
  }
  return r;
}

size_t encode(const ControlData& d, uint8_t* out, size_t capacity)
{
  const Layout* l = layout_for(d.version);
  if (!l || capacity < l->size) return 0;
  std::memset(out, 0, l->size);
  std::memcpy(out, "RGme", 4);
  out[4] = d.version;
  out[5] = d.packet_number;
  out[6] = d.players_per_team;
  size_t o = 7;
  if (l->has_competition_phase) {
    out[o++] = d.competition_phase;
    out[o++] = d.competition_type;
  } else {
    out[o++] = d.competition_type;
    out[o++] = d.stopped;
  }
  out[o++] = d.game_phase;
  out[o++] = d.state;
  out[o++] = d.set_play;
  out[o++] = d.first_half;
  out[o++] = d.kicking_team;
  put_u16(out + 14, static_cast<uint16_t>(d.secs_remaining));
  put_u16(out + 16, static_cast<uint16_t>(d.secondary_time));
  for (int t = 0; t < 2; ++t) {
    uint8_t* p = out + kTeamsOffset + t * l->team_info_size;
    const TeamInfo& ti = d.teams[t];
    p[0] = ti.team_number;
    p[1] = ti.field_player_colour;
    p[2] = ti.goalkeeper_colour;
    p[3] = ti.goalkeeper;
    p[4] = ti.score;
    p[5] = ti.penalty_shot;
    put_u16(p + 6, ti.single_shots);
    put_u16(p + 8, ti.message_budget);
    for (int i = 0; i < kMaxPlayers; ++i) {
      uint8_t* q = p + kTeamFixed + i * l->robot_info_size;
      q[0] = ti.players[i].penalty;
      q[1] = ti.players[i].secs_till_unpenalised;
      if (l->robot_info_size > 2) q[2] = ti.players[i].cautions;
    }
  }
  return l->size;
}

std::array<uint8_t, kReturnSize> encode_return(const ReturnData& r)
{
  std::array<uint8_t, kReturnSize> b{};
  std::memcpy(b.data(), "RGrt", 4);
  b[4] = kReturnVersion;
  b[5] = r.player_number;
  b[6] = r.team_number;
  b[7] = r.fallen;
  for (int i = 0; i < 3; ++i) put_f32(b.data() + 8 + 4 * i, r.pose[i]);
  put_f32(b.data() + 20, r.ball_age_s);
  put_f32(b.data() + 24, r.ball[0]);
  put_f32(b.data() + 28, r.ball[1]);
  return b;
}

std::optional<ReturnData> parse_return(const uint8_t* data, size_t len)
{
  if (len != kReturnSize || std::memcmp(data, "RGrt", 4) != 0 || data[4] != kReturnVersion) return std::nullopt;
  ReturnData r;
  r.player_number = data[5];
  r.team_number = data[6];
  r.fallen = data[7];
  for (int i = 0; i < 3; ++i) r.pose[i] = get_f32(data + 8 + 4 * i);
  r.ball_age_s = get_f32(data + 20);
  r.ball[0] = get_f32(data + 24);
  r.ball[1] = get_f32(data + 28);
  return r;
}

void PenaltyCounter::reset()
{
  for (auto& t : counts_) t.fill(0);
  for (auto& t : last_penalty_) t.fill(kPenaltyNone);
}

bool PenaltyCounter::update(const ControlData& d)
{
  const uint8_t substitute = d.version >= 20 ? kPenaltySubstituteV20 : kPenaltySubstituteV18;
  bool new_game = !have_last_;
  // The same two teams may come in the other order (the packet lists teams, not sides): keep
  // counts with the team number, not with the slot.
  const bool same_order = d.teams[0].team_number == team_numbers_[0] && d.teams[1].team_number == team_numbers_[1];
  const bool swapped = d.teams[0].team_number == team_numbers_[1] && d.teams[1].team_number == team_numbers_[0];
  if (!same_order && !swapped) new_game = true;
  if (d.state == kStateInitial && d.first_half && have_last_ && !(last_state_ == kStateInitial && last_first_half_))
    new_game = true;
  if (new_game) {
    reset();
    ++games_;
    team_numbers_ = {d.teams[0].team_number, d.teams[1].team_number};
  } else if (swapped && !same_order) {
    std::swap(counts_[0], counts_[1]);
    std::swap(last_penalty_[0], last_penalty_[1]);
    team_numbers_ = {d.teams[0].team_number, d.teams[1].team_number};
  }
  for (int t = 0; t < 2; ++t) {
    for (int i = 0; i < kMaxPlayers; ++i) {
      const uint8_t p = d.teams[t].players[i].penalty;
      if (p != kPenaltyNone && p != substitute && last_penalty_[t][i] == kPenaltyNone) ++counts_[t][i];
      last_penalty_[t][i] = p;
    }
  }
  last_state_ = d.state;
  last_first_half_ = d.first_half;
  have_last_ = true;
  return new_game;
}

}  // namespace naostack::gamecontroller
