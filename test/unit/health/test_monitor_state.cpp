// Unit tests of the monitor's state (monitor/monitor_state.hpp): no DDS, no HTTP.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "monitor/monitor_state.hpp"

using namespace naostack::monitor;
namespace fs = std::filesystem;

namespace {

constexpr uint64_t kS = 1000000000ull;

nao::RobotHealth health(const std::string& name, int player, uint32_t falls = 0)
{
  nao::RobotHealth h;
  h.robot_name(name);
  h.player_number(static_cast<uint8_t>(player));
  h.team_number(5);
  h.battery_charge(0.5f);
  h.falls(falls);
  h.hottest_joint(10);
  h.joint_temperature_c()[10] = 60.f;
  return h;
}

std::string read(const fs::path& p)
{
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct TempFile {
  fs::path path = fs::temp_directory_path() / ("naostack_monitor_unit_" + std::to_string(getpid()) + ".csv");
  ~TempFile() { fs::remove(path); }
};

}  // namespace

TEST(Sanitize, KeepsValidUtf8ReplacesEverythingElseAndCutsOnCharacters)
{
  EXPECT_EQ(sanitize("nao21"), "nao21");
  EXPECT_EQ(sanitize("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(sanitize("a\xff\xfe"
                     "b"),
            "a??b");
  EXPECT_EQ(sanitize("a\x01\x1b[2J\n"), "a??[2J?");
  EXPECT_EQ(sanitize("\xc3"), "?");                    // truncated sequence
  EXPECT_EQ(sanitize("\xc0\xaf"), "??");               // overlong
  EXPECT_EQ(sanitize("\xed\xa0\x80"), "???");          // surrogate
  EXPECT_EQ(sanitize("ab\xf0\x9f\x98\x80", 5), "ab");  // a 4-byte character does not fit: cut before it
  EXPECT_EQ(sanitize(std::string(100, 'x'), 32).size(), 32u);
}

TEST(Json, EscapesStringsAndWritesNaNAsNull)
{
  std::string o;
  json_string(o, "a\"b\\c\n<script>&");
  EXPECT_EQ(o, "\"a\\\"b\\\\c\\n\\u003cscript\\u003e\\u0026\"");
  o.clear();
  json_number(o, NAN);
  o += ',';
  json_number(o, INFINITY);
  o += ',';
  json_number(o, 3);
  o += ',';
  json_number(o, 0.25);
  EXPECT_EQ(o, "null,null,3,0.25");
}

TEST(Encoding, Base64CsvAndThumbnailColours)
{
  const uint8_t d[] = {'M', 'a', 'n', 'M', 'a'};
  EXPECT_EQ(base64(d, 3), "TWFu");
  EXPECT_EQ(base64(d, 5), "TWFuTWE=");
  EXPECT_EQ(base64(d, 1), "TQ==");
  EXPECT_EQ(csv_field("nao21"), "nao21");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("=1+1"), "\"'=1+1\"");
  uint8_t rgb[3];
  thumbnail_rgb(static_cast<uint16_t>((128 >> 2) << 10 | (128 >> 3) << 5 | (128 >> 3)), rgb);  // grey
  for (int i = 0; i < 3; ++i) EXPECT_EQ(rgb[i], 128);
  thumbnail_rgb(static_cast<uint16_t>((95 >> 2) << 10 | (95 >> 3) << 5 | (100 >> 3)), rgb);  // field green
  EXPECT_GT(rgb[1], rgb[0] + 40);
  EXPECT_GT(rgb[1], rgb[2] + 40);
}

TEST(MonitorState, RobotGoesOfflineByTimeoutOrLostWriterAndBackOnline)
{
  MonitorState s({2.5, 64, ""});
  s.on_health(health("alpha", 1), "w1", 1 * kS);
  s.on_health(health("bravo", 2), "w2", 1 * kS);
  EXPECT_TRUE(s.online("alpha"));
  EXPECT_EQ(s.selected(), "alpha");  // the first robot seen is shown
  s.tick(3 * kS);
  EXPECT_TRUE(s.online("alpha"));
  s.on_writer_lost("w2", 3 * kS);
  EXPECT_FALSE(s.online("bravo"));
  s.tick(static_cast<uint64_t>(3.6 * kS));  // alpha silent for 2.6 s
  EXPECT_FALSE(s.online("alpha"));
  s.on_health(health("alpha", 1), "w3", 4 * kS);
  EXPECT_TRUE(s.online("alpha"));
  const std::string j = s.json(4 * kS);
  EXPECT_NE(j.find("\"name\":\"bravo\",\"online\":false"), std::string::npos) << j;
  EXPECT_NE(j.find("\"hottest_joint\":\"LKneePitch\""), std::string::npos) << j;
}

TEST(MonitorState, ProtocolCountsFallsPenaltiesAndReplacements)
{
  TempFile f;
  {
    MonitorState s({2.5, 64, f.path.string()});
    s.on_health(health("alpha", 2, 7), "w1", 1 * kS);  // 7 falls before we watched: not counted
    s.on_health(health("alpha", 2, 9), "w1", 2 * kS);  // two more
    s.on_health(health("alpha", 2, 1), "w1", 3 * kS);  // restarted: counter began again
    s.on_health(health("alpha", 2, 2), "w1", 4 * kS);
    nao::GameState g;
    g.state(3);
    g.players_per_team(5);
    g.teams()[0].team_number(5);
    g.teams()[0].players()[1].penalty(4);
    s.on_game_state(g, 5 * kS);
    s.on_game_state(g, 6 * kS);  // still the same penalty
    g.teams()[0].players()[1].penalty(0);
    s.on_game_state(g, 7 * kS);
    g.teams()[0].players()[1].penalty(4);
    s.on_game_state(g, 8 * kS);
    s.on_writer_lost("w1", 9 * kS);
    s.on_health(health("spare", 2), "w2", 10 * kS);  // takes alpha's number
    const std::string csv = s.protocol_csv();
    EXPECT_NE(csv.find("\nalpha,5,0,3,2,0,1,0,"), std::string::npos) << csv;  // falls 3, penalties 2
    EXPECT_NE(csv.find("\nspare,5,2,0,0,1,0,1,"), std::string::npos) << csv;
  }
  const std::string log = read(f.path);
  EXPECT_EQ(log.rfind("time_utc,game_state,secs_remaining,robot,team,player,event,detail\n", 0), 0u);
  EXPECT_NE(log.find(",alpha,5,2,fall,2 this session"), std::string::npos) << log;
  EXPECT_NE(log.find(",playing,0,alpha,5,2,penalty,penalty 4"), std::string::npos) << log;
  EXPECT_NE(log.find(",alpha,5,2,offline,liveliness lost"), std::string::npos) << log;
  EXPECT_NE(log.find(",spare,5,2,replacement,replaces alpha as player 2"), std::string::npos) << log;
}

TEST(MonitorState, GarbageNamesAreSafeAndRowsAreBounded)
{
  MonitorState s({2.5, 8, ""});
  s.on_health(health("keep", 1), "w0", 1 * kS);
  for (int i = 0; i < 50; ++i) {
    std::string name = "<b>\x01\xff" + std::to_string(i);
    s.on_health(health(name, 3), "wg", (2 + i) * kS);
    s.tick((2 + i) * kS + 1);
  }
  s.on_health(health("", 4), "0123456789abcdef", 60 * kS);
  EXPECT_EQ(s.robot_count(), 8u);
  EXPECT_TRUE(s.online("(unnamed 01234567)"));
  const std::string j = s.json(60 * kS);
  EXPECT_EQ(j.find('<'), std::string::npos);
  EXPECT_EQ(j.find('\x01'), std::string::npos);
  EXPECT_NE(j.find("\"name\":\"keep\""), std::string::npos) << "the selected robot is never dropped";
  EXPECT_NE(j.find("\\u003cb\\u003e??49"), std::string::npos) << j;
}

TEST(MonitorState, LiveViewOfTheSelectedRobot)
{
  MonitorState s({2.5, 64, ""});
  s.on_health(health("alpha", 1), "w1", 1 * kS);
  s.on_health(health("bravo", 2), "w2", 1 * kS);
  EXPECT_FALSE(s.select("nobody"));
  EXPECT_TRUE(s.select("bravo"));
  nao::Thumbnail t;
  t.width(2);
  t.height(1);
  t.pixels() = {0, 0xffff};
  s.on_thumbnail(t, 2 * kS);
  nao::Thumbnail bad;
  bad.camera(1);
  bad.width(40);
  bad.height(60);
  bad.pixels().resize(10);  // does not match its size: ignored
  s.on_thumbnail(bad, 2 * kS);
  nao::FieldBoundary b;
  b.valid(true);
  nao::Point2 p;
  p.x(NAN);
  p.y(100);
  b.hull_image().push_back(p);
  s.on_field_boundary(b, 2 * kS);
  const std::string j = s.json(2 * kS);
  EXPECT_NE(j.find("\"live\":{\"robot\":\"bravo\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"thumb_w\":2,\"thumb_h\":1,\"thumb_rgb\":\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"boundary\":[[null,100]]"), std::string::npos) << j;
  EXPECT_NE(j.find("\"camera\":1,\"thumb_age_s\":-1,\"thumb_w\":0"), std::string::npos) << j;
  const uint64_t v = s.version();
  EXPECT_EQ(s.wait_change(v, 10), v);  // nothing changed: times out
  s.tick(2 * kS);
  s.on_health(health("alpha", 1), "w1", 3 * kS);
  EXPECT_GT(s.wait_change(v, 10), v);
}

TEST(MonitorState, ShowsRestartsAndTheProcessesNotReadyAsHealthReportsThem)
{
  MonitorState s({2.5, 64, ""});
  auto h = health("alpha", 1);
  h.launcher_age_s(0.4f);
  h.restarts(4);
  h.restarts_window(2);
  h.restarts_window_s(60.f);
  h.not_ready().push_back("perception");
  h.not_ready_states().push_back(nao::PROCESS_FAILED);
  h.not_ready().push_back("gamecontroller");
  h.not_ready_states().push_back(nao::PROCESS_MISSING);
  h.not_ready().push_back("<x>\x01");  // garbage name, and no state for it
  h.cameras_enabled(2);
  h.cameras_streaming(1);
  h.camera_dropped(7);
  h.warnings(nao::WARN_RESTARTS | nao::WARN_PROCESS_FAILED);
  h.warning_names().push_back("restarts");
  h.warning_names().push_back("process_failed");
  s.on_health(h, "w1", 1 * kS);
  auto b = health("bravo", 2);
  b.launcher_age_s(NAN);  // no launcher: as health sends it
  s.on_health(b, "w2", 1 * kS);

  const std::string j = s.json(1 * kS);
  EXPECT_NE(j.find("\"launcher_age_s\":0.4,\"restarts\":4,\"restarts_window\":2,\"restarts_window_s\":60,"
                   "\"not_ready\":[{\"name\":\"perception\",\"state\":\"failed\"},"
                   "{\"name\":\"gamecontroller\",\"state\":\"missing\"},"
                   "{\"name\":\"\\u003cx\\u003e?\",\"state\":\"?\"}]"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"warning_names\":[\"restarts\",\"process_failed\"]"), std::string::npos) << j;
  const auto bravo = j.find("\"name\":\"bravo\"");
  ASSERT_NE(bravo, std::string::npos);
  EXPECT_NE(
      j.find("\"launcher_age_s\":null,\"restarts\":0,\"restarts_window\":0,\"restarts_window_s\":0,\"not_ready\":[]",
             bravo),
      std::string::npos)
      << j;

  const std::string t = s.text(1 * kS);
  EXPECT_NE(t.find("restarts"), std::string::npos) << t;
  const auto alpha_line = t.substr(t.find("alpha"), t.find('\n', t.find("alpha")) - t.find("alpha"));
  EXPECT_NE(alpha_line.find(" 4/2 "), std::string::npos) << alpha_line;
  EXPECT_NE(alpha_line.find(" 1/2 "), std::string::npos) << alpha_line;  // cameras streaming/enabled
  EXPECT_NE(j.find("\"camera_dropped\":7,\"cameras_enabled\":2,\"cameras_streaming\":1"), std::string::npos) << j;
  EXPECT_NE(alpha_line.find("not ready: perception(failed) gamecontroller(missing) <x>?(?)"), std::string::npos)
      << alpha_line;
  const auto bravo_line = t.substr(t.find("bravo"), t.find('\n', t.find("bravo")) - t.find("bravo"));
  EXPECT_EQ(bravo_line.find("not ready"), std::string::npos) << bravo_line;

  // Health's next sample: everything up again. The list follows it.
  h.not_ready().clear();
  h.not_ready_states().clear();
  h.warnings(0);
  h.warning_names().clear();
  s.on_health(h, "w1", 2 * kS);
  EXPECT_NE(s.json(2 * kS).find("\"restarts\":4,\"restarts_window\":2,\"restarts_window_s\":60,\"not_ready\":[]"),
            std::string::npos);
  EXPECT_EQ(process_state_name(nao::PROCESS_BACKOFF), "backoff");
  EXPECT_EQ(process_state_name(77), "77");
}
