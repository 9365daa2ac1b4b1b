// GameController protocol: packets built byte by byte to the published struct layout of
// RoboCupGameControlData.h (version 18: 118 bytes; version 20: 158 bytes) and return packets
// ("RGrt" v4, 32 bytes) checked the same way. Nothing here uses the library's encoder to make
// its inputs.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "services/gamecontroller/gc_protocol.hpp"

using namespace naostack::gamecontroller;

namespace {

// Version 18, by hand: header(4) version packetNumber playersPerTeam competitionPhase
// competitionType gamePhase state setPlay firstHalf kickingTeam secsRemaining(i16 LE)
// secondaryTime(i16 LE) then 2 x TeamInfo {teamNumber fieldPlayerColour goalkeeperColour
// goalkeeper score penaltyShot singleShots(u16) messageBudget(u16) players[20]{penalty, secs}}.
std::vector<uint8_t> v18_packet(uint8_t team_a = 5, uint8_t team_b = 12)
{
  std::vector<uint8_t> b;
  b.insert(b.end(), {'R', 'G', 'm', 'e'});
  b.push_back(18);      // version
  b.push_back(42);      // packetNumber
  b.push_back(7);       // playersPerTeam
  b.push_back(1);       // competitionPhase: playoff
  b.push_back(0);       // competitionType
  b.push_back(2);       // gamePhase: overtime
  b.push_back(3);       // state: playing
  b.push_back(4);       // setPlay: kick-in
  b.push_back(1);       // firstHalf
  b.push_back(team_b);  // kickingTeam
  b.push_back(0x58);
  b.push_back(0x02);  // secsRemaining = 600
  b.push_back(0xF6);
  b.push_back(0xFF);  // secondaryTime = -10
  for (int t = 0; t < 2; ++t) {
    b.push_back(t == 0 ? team_a : team_b);  // teamNumber
    b.push_back(t == 0 ? 0 : 1);            // fieldPlayerColour: blue / red
    b.push_back(t == 0 ? 2 : 3);            // goalkeeperColour
    b.push_back(1);                         // goalkeeper
    b.push_back(t == 0 ? 3 : 1);            // score
    b.push_back(0);                         // penaltyShot
    b.push_back(0x05);
    b.push_back(0x00);  // singleShots = 5
    b.push_back(0xB0);
    b.push_back(0x04);  // messageBudget = 1200
    for (int i = 0; i < 20; ++i) {
      b.push_back(t == 0 && i == 2 ? 2 : 0);   // player 3 of team a: pushing
      b.push_back(t == 0 && i == 2 ? 45 : 0);  // 45 s till unpenalised
    }
  }
  return b;
}

// Version 20: competitionType, stopped in place of competitionPhase, competitionType;
// RobotInfo {penalty, secsTillUnpenalised, cautions}.
std::vector<uint8_t> v20_packet()
{
  std::vector<uint8_t> b;
  b.insert(b.end(), {'R', 'G', 'm', 'e'});
  b.push_back(20);  // version
  b.push_back(9);   // packetNumber
  b.push_back(5);   // playersPerTeam
  b.push_back(1);   // competitionType
  b.push_back(1);   // stopped
  b.push_back(0);   // gamePhase
  b.push_back(1);   // state: ready
  b.push_back(0);   // setPlay
  b.push_back(0);   // firstHalf
  b.push_back(5);   // kickingTeam
  b.push_back(0x2C);
  b.push_back(0x01);  // secsRemaining = 300
  b.push_back(0x00);
  b.push_back(0x00);
  for (int t = 0; t < 2; ++t) {
    b.insert(b.end(), {static_cast<uint8_t>(t == 0 ? 5 : 7), 0, 0, 1, 0, 0});
    b.push_back(0);
    b.push_back(0);
    b.push_back(0x10);
    b.push_back(0x27);  // messageBudget = 10000
    for (int i = 0; i < 20; ++i) {
      b.push_back(t == 1 && i == 4 ? 10 : 0);  // penalty
      b.push_back(t == 1 && i == 4 ? 30 : 0);  // secs
      b.push_back(t == 1 && i == 4 ? 2 : 0);   // cautions
    }
  }
  return b;
}

}  // namespace

TEST(GcProtocol, Version18PacketIs118BytesByHand)
{
  EXPECT_EQ(v18_packet().size(), 118u);
}
TEST(GcProtocol, Version20PacketIs158BytesByHand)
{
  EXPECT_EQ(v20_packet().size(), 158u);
}
TEST(GcProtocol, PacketSizesOfTheLayouts)
{
  EXPECT_EQ(packet_size(18), 118u);
  EXPECT_EQ(packet_size(20), 158u);
  EXPECT_EQ(packet_size(17), 0u);
}

TEST(GcProtocol, ParsesEveryFieldOfVersion18)
{
  const auto b = v18_packet();
  const auto r = parse(b.data(), b.size(), 18, 5);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& d = r.data;
  EXPECT_EQ(d.version, 18);
  EXPECT_EQ(d.packet_number, 42);
  EXPECT_EQ(d.players_per_team, 7);
  EXPECT_EQ(d.competition_phase, 1);
  EXPECT_EQ(d.competition_type, 0);
  EXPECT_EQ(d.game_phase, 2);
  EXPECT_EQ(d.state, kStatePlaying);
  EXPECT_EQ(d.set_play, 4);
  EXPECT_EQ(d.first_half, 1);
  EXPECT_EQ(d.kicking_team, 12);
  EXPECT_EQ(d.secs_remaining, 600);
  EXPECT_EQ(d.secondary_time, -10);
  EXPECT_EQ(d.teams[0].team_number, 5);
  EXPECT_EQ(d.teams[1].team_number, 12);
  EXPECT_EQ(d.teams[1].field_player_colour, 1);
  EXPECT_EQ(d.teams[1].goalkeeper_colour, 3);
  EXPECT_EQ(d.teams[0].score, 3);
  EXPECT_EQ(d.teams[0].single_shots, 5);
  EXPECT_EQ(d.teams[0].message_budget, 1200);
  EXPECT_EQ(d.teams[0].players[2].penalty, 2);
  EXPECT_EQ(d.teams[0].players[2].secs_till_unpenalised, 45);
  EXPECT_EQ(d.teams[0].players[3].penalty, 0);
  EXPECT_EQ(d.teams[1].players[19].penalty, 0);
  EXPECT_EQ(d.stopped, 0);
}

TEST(GcProtocol, LastPlayerOfSecondTeamIsAtTheEndOfTheVersion18Packet)
{
  auto b = v18_packet();
  b[116] = 15;  // teams[1].players[19].penalty = manual
  b[117] = 9;
  const auto r = parse(b.data(), b.size(), 18, 5);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.data.teams[1].players[19].penalty, 15);
  EXPECT_EQ(r.data.teams[1].players[19].secs_till_unpenalised, 9);
  // teams[1] starts at 18 + 50 = 68.
  b[68] = 99;
  EXPECT_EQ(parse(b.data(), b.size(), 18, 99).data.teams[1].team_number, 99);
}

TEST(GcProtocol, ParsesVersion20WhenConfigured)
{
  const auto b = v20_packet();
  const auto r = parse(b.data(), b.size(), 20, 7);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.data.competition_type, 1);
  EXPECT_EQ(r.data.stopped, 1);
  EXPECT_EQ(r.data.state, kStateReady);
  EXPECT_EQ(r.data.secs_remaining, 300);
  EXPECT_EQ(r.data.teams[1].team_number, 7);
  EXPECT_EQ(r.data.teams[1].message_budget, 10000);
  EXPECT_EQ(r.data.teams[1].players[4].penalty, 10);
  EXPECT_EQ(r.data.teams[1].players[4].secs_till_unpenalised, 30);
  EXPECT_EQ(r.data.teams[1].players[4].cautions, 2);
  EXPECT_EQ(r.data.teams[1].players[5].penalty, 0);
}

TEST(GcProtocol, RejectsShortPacketsAtEveryLength)
{
  const auto b = v18_packet();
  for (size_t n = 0; n < b.size(); ++n) {
    const auto r = parse(b.data(), n, 18, 5);
    EXPECT_EQ(r.error, ParseError::size) << n << " bytes";
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(GcProtocol, RejectsLongPackets)
{
  auto b = v18_packet();
  b.push_back(0);
  EXPECT_EQ(parse(b.data(), b.size(), 18, 5).error, ParseError::size);
}

TEST(GcProtocol, RejectsOtherVersionsAndNamesThem)
{
  const auto v20 = v20_packet();
  const auto r = parse(v20.data(), v20.size(), 18, 5);
  EXPECT_EQ(r.error, ParseError::version);
  EXPECT_NE(r.message.find("version 20"), std::string::npos) << r.message;
  const auto v18 = v18_packet();
  EXPECT_EQ(parse(v18.data(), v18.size(), 20, 5).error, ParseError::version);
  auto v17 = v18_packet();
  v17[4] = 17;
  EXPECT_EQ(parse(v17.data(), v17.size(), 18, 5).error, ParseError::version);
}

TEST(GcProtocol, RejectsWrongHeader)
{
  auto b = v18_packet();
  b[3] = 'x';
  EXPECT_EQ(parse(b.data(), b.size(), 18, 5).error, ParseError::header);
  auto rt = v18_packet();
  std::memcpy(rt.data(), "RGrt", 4);
  EXPECT_EQ(parse(rt.data(), rt.size(), 18, 5).error, ParseError::header);
}

TEST(GcProtocol, RejectsPacketsOfAnotherGame)
{
  const auto b = v18_packet(20, 21);
  const auto r = parse(b.data(), b.size(), 18, 5);
  EXPECT_EQ(r.error, ParseError::team);
  EXPECT_NE(r.message.find("team 5"), std::string::npos) << r.message;
  // Either slot may be ours.
  const auto c = v18_packet(3, 5);
  EXPECT_TRUE(parse(c.data(), c.size(), 18, 5).ok());
}

TEST(GcProtocol, EncoderReproducesTheHandBuiltBytes)
{
  for (const auto& b : {v18_packet(), v20_packet()}) {
    const auto r = parse(b.data(), b.size(), b[4], 5);
    ASSERT_TRUE(r.ok());
    std::vector<uint8_t> out(200, 0xAA);
    ASSERT_EQ(encode(r.data, out.data(), out.size()), b.size());
    out.resize(b.size());
    EXPECT_EQ(out, b);
  }
}

TEST(GcProtocol, ReturnPacketLayoutByteByByte)
{
  ReturnData r;
  r.player_number = 3;
  r.team_number = 5;
  r.fallen = 1;
  r.pose = {1500.f, -250.f, 0.5f};
  r.ball_age_s = -1.f;
  r.ball = {100.f, 0.f};
  const auto b = encode_return(r);
  ASSERT_EQ(b.size(), 32u);
  EXPECT_EQ(std::memcmp(b.data(), "RGrt", 4), 0);
  EXPECT_EQ(b[4], 4);  // version
  EXPECT_EQ(b[5], 3);  // playerNum
  EXPECT_EQ(b[6], 5);  // teamNum
  EXPECT_EQ(b[7], 1);  // fallen
  // pose[0] = 1500.0f = 0x44BB8000, little-endian at offset 8.
  const uint8_t x[4] = {0x00, 0x80, 0xBB, 0x44};
  EXPECT_EQ(std::memcmp(b.data() + 8, x, 4), 0);
  // pose[1] = -250.0f = 0xC37A0000 at 12.
  const uint8_t y[4] = {0x00, 0x00, 0x7A, 0xC3};
  EXPECT_EQ(std::memcmp(b.data() + 12, y, 4), 0);
  // pose[2] = 0.5f = 0x3F000000 at 16.
  const uint8_t th[4] = {0x00, 0x00, 0x00, 0x3F};
  EXPECT_EQ(std::memcmp(b.data() + 16, th, 4), 0);
  // ballAge = -1.0f = 0xBF800000 at 20.
  const uint8_t age[4] = {0x00, 0x00, 0x80, 0xBF};
  EXPECT_EQ(std::memcmp(b.data() + 20, age, 4), 0);
  // ball[0] = 100.0f = 0x42C80000 at 24, ball[1] = 0 at 28.
  const uint8_t bx[4] = {0x00, 0x00, 0xC8, 0x42};
  EXPECT_EQ(std::memcmp(b.data() + 24, bx, 4), 0);
  const uint8_t zero[4] = {0, 0, 0, 0};
  EXPECT_EQ(std::memcmp(b.data() + 28, zero, 4), 0);

  const auto back = parse_return(b.data(), b.size());
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->player_number, 3);
  EXPECT_FLOAT_EQ(back->pose[0], 1500.f);
  EXPECT_EQ(parse_return(b.data(), 31), std::nullopt);
}

TEST(PenaltyCounter, CountsEachNewPenaltyOncePerPlayer)
{
  auto b = v18_packet();
  PenaltyCounter pc;
  ControlData d = parse(b.data(), b.size(), 18, 5).data;
  EXPECT_TRUE(pc.update(d));  // first packet starts a game
  EXPECT_EQ(pc.count(0, 2), 1);
  // Still penalized in the next packets: not counted again.
  EXPECT_FALSE(pc.update(d));
  EXPECT_EQ(pc.count(0, 2), 1);
  // Unpenalized, then penalized again (leaving the field).
  d.teams[0].players[2].penalty = kPenaltyNone;
  pc.update(d);
  d.teams[0].players[2].penalty = 6;
  pc.update(d);
  EXPECT_EQ(pc.count(0, 2), 2);
  // Substitution is not a foul.
  d.teams[1].players[6].penalty = kPenaltySubstituteV18;
  pc.update(d);
  EXPECT_EQ(pc.count(1, 6), 0);
  EXPECT_EQ(pc.count(0, 0), 0);
}

TEST(PenaltyCounter, KeepsCountsWithTheTeamWhenTheOrderSwaps)
{
  auto b = v18_packet();
  ControlData d = parse(b.data(), b.size(), 18, 5).data;
  PenaltyCounter pc;
  pc.update(d);
  std::swap(d.teams[0], d.teams[1]);
  EXPECT_FALSE(pc.update(d));
  EXPECT_EQ(pc.count(1, 2), 1);  // team 5 is now in slot 1
  EXPECT_EQ(pc.count(0, 2), 0);
}

TEST(PenaltyCounter, ResetsForANewGame)
{
  auto b = v18_packet();
  ControlData d = parse(b.data(), b.size(), 18, 5).data;
  PenaltyCounter pc;
  pc.update(d);
  d.state = kStateFinished;
  d.first_half = 0;
  pc.update(d);
  EXPECT_EQ(pc.count(0, 2), 1);
  // Next game: back to INITIAL of the first half.
  d.state = kStateInitial;
  d.first_half = 1;
  d.teams[0].players[2].penalty = kPenaltyNone;
  EXPECT_TRUE(pc.update(d));
  EXPECT_EQ(pc.count(0, 2), 0);
  EXPECT_EQ(pc.games(), 2u);
  // Other opponent: also a new game.
  d.state = kStatePlaying;
  pc.update(d);
  d.teams[1].team_number = 33;
  EXPECT_TRUE(pc.update(d));
}
