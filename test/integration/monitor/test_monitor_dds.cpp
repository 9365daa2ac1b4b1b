// naostack-monitor against simulated robots over real Fast DDS (loopback profile), read back
// through its HTTP API: values, offline within 3 s, live view, game state, protocol, bad input.
#include <gtest/gtest.h>

#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "test/integration/monitor/mini_json.hpp"
#include "test/support/process.hpp"

using naostack::test::Process;
using naostack::test::read_file;
using naostack::testing::Json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Monitor {
  int port = naostack::test::free_port();
  naostack::test::TempDir dir{"naostack-monitor-test"};
  std::unique_ptr<Process> proc;
  explicit Monitor(std::vector<std::string> extra = {})
  {
    std::vector<std::string> argv = {naostack::test::bin("naostack-monitor"), "--port", std::to_string(port),
                                     "--protocol", (dir / "protocol.csv").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    proc = std::make_unique<Process>(argv);
    // Up when the API answers.
    const auto end = Clock::now() + std::chrono::seconds(15);
    while (Clock::now() < end) {
      if (client().Get("/api/state")) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "naostack-monitor did not answer on port " << port;
  }
  httplib::Client client() const
  {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(2);
    c.set_read_timeout(5);
    return c;
  }
  Json state() const
  {
    auto c = client();
    auto r = c.Get("/api/state");
    if (!r || r->status != 200) throw std::runtime_error("GET /api/state failed");
    return Json::parse(r->body);  // throws on anything that is not strict JSON
  }
  const Json* robot(const Json& s, const std::string& name) const
  {
    for (const auto& r : s["robots"].arr) {
      if (r["name"].str == name) return &r;
    }
    return nullptr;
  }
  // Polls until pred(state) or timeout; returns the time it took (or -1).
  template <class Pred> double wait(Pred pred, double timeout_s) const
  {
    const auto t0 = Clock::now();
    while (std::chrono::duration<double>(Clock::now() - t0).count() < timeout_s) {
      if (pred(state())) return std::chrono::duration<double>(Clock::now() - t0).count();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
};

std::unique_ptr<Process> robots(std::vector<std::string> args)
{
  args.insert(args.begin(), naostack::test::bin("naostack-sim-robots"));
  auto p = std::make_unique<Process>(args);
  EXPECT_EQ(p->next_line_starting("ready", 20000ms), "ready") << "sim robots did not start";
  return p;
}

bool online(const Monitor& m, const Json& s, const std::string& name)
{
  const Json* r = m.robot(s, name);
  return r && r->operator[]("online").b;
}

}  // namespace

TEST(Monitor, ShowsRobotsWithTheirValuesAndAKilledRobotGoesOfflineWithin3s)
{
  Monitor m;
  // alpha's perception crash-looped into the restart limit (the launcher's view, as health folds it).
  auto alpha =
      robots({"--robot", "alpha", "--player", "1", "--perception", "--game", "--restarts", "4", "--restarts-window",
              "2", "--not-ready", "perception:failed", "--not-ready", "gamecontroller:missing"});
  auto bravo = robots({"--robot", "bravo", "--player", "2", "--falls-every", "2", "--battery", "0.1"});
  ASSERT_GE(m.wait([&](const Json& s) { return online(m, s, "alpha") && online(m, s, "bravo"); }, 15), 0)
      << "both robots online";

  const Json s = m.state();
  const Json& a = *m.robot(s, "alpha");
  EXPECT_DOUBLE_EQ(a["battery"].num, 0.75);
  EXPECT_DOUBLE_EQ(a["cpu_c"].num, 58.5);
  EXPECT_EQ(a["hottest_joint"].str, "RHand");
  EXPECT_DOUBLE_EQ(a["hottest_c"].num, 59);
  EXPECT_EQ(a["player"].num, 1);
  EXPECT_EQ(a["team"].num, 5);
  EXPECT_EQ(a["version"].str, "sim0123456789");
  EXPECT_EQ(a["lost_frames"].num, 3);
  EXPECT_EQ(a["camera_dropped"].num, 7);
  EXPECT_EQ(a["cameras_enabled"].num, 2);
  EXPECT_EQ(a["cameras_streaming"].num, 1);
  EXPECT_EQ(a["restarts"].num, 4);
  EXPECT_EQ(a["restarts_window"].num, 2);
  EXPECT_EQ(a["restarts_window_s"].num, 60);
  EXPECT_DOUBLE_EQ(a["launcher_age_s"].num, 0.5);
  ASSERT_EQ(a["not_ready"].arr.size(), 2u);
  EXPECT_EQ(a["not_ready"][0]["name"].str, "perception");
  EXPECT_EQ(a["not_ready"][0]["state"].str, "failed");
  EXPECT_EQ(a["not_ready"][1]["name"].str, "gamecontroller");
  EXPECT_EQ(a["not_ready"][1]["state"].str, "missing");
  ASSERT_EQ(a["warning_names"].arr.size(), 2u);
  EXPECT_EQ(a["warning_names"][0].str, "restarts");
  EXPECT_EQ(a["warning_names"][1].str, "process_failed");
  const Json& b = *m.robot(s, "bravo");
  ASSERT_EQ(b["warning_names"].arr.size(), 1u);
  EXPECT_EQ(b["warning_names"][0].str, "battery_low");
  // bravo has no launcher: nothing claimed about its processes.
  EXPECT_TRUE(b["launcher_age_s"].is_null());
  EXPECT_EQ(b["restarts"].num, 0);
  EXPECT_TRUE(b["not_ready"].arr.empty());

  // Live view of alpha: thumbnail, boundary, obstacles, us grid, fused model, frame rates.
  ASSERT_EQ(m.client().Post("/api/select?robot=alpha", "", "text/plain")->status, 200);
  EXPECT_EQ(m.client().Post("/api/select?robot=nobody", "", "text/plain")->status, 404);
  ASSERT_GE(m.wait(
                [](const Json& s) {
                  const Json& l = s["live"];
                  return l["robot"].str == "alpha" && l["cameras"][0]["thumb_w"].num == 40 &&
                         l["cameras"][0]["boundary"].arr.size() == 17 && l["cameras"][0]["obstacles"].arr.size() == 1 &&
                         l["us"].arr.size() == 1 && !l["grid"].is_null() && l["model"].arr.size() == 2;
                },
                10),
            0)
      << m.state()["live"]["cameras"][0]["thumb_w"].num;
  const Json l = m.state()["live"];
  EXPECT_EQ(l["cameras"][0]["thumb_rgb"].str.size(), 40u * 60u * 3u / 3u * 4u);
  EXPECT_EQ(l["grid"]["cells"].num, 80);
  ASSERT_EQ(l["topics"].arr.size(), 2u);
  EXPECT_EQ(l["topics"][0]["topic"].str, "hal_nao:nao/sensors");
  EXPECT_NEAR(l["topics"][0]["rate_hz"].num, 83.3, 1e-3);

  // Game state and the protocol: bravo (player 2) is penalized 5 s after alpha's start, and
  // falls every 2 s.
  ASSERT_GE(m.wait(
                [&](const Json& s) {
                  const Json* r = m.robot(s, "bravo");
                  return s["game"]["state"].str == "playing" && r && (*r)["penalties"].num == 1 &&
                         (*r)["falls"].num >= 1;
                },
                12),
            0);

  // bravo's stack dies (no goodbye): offline by liveliness or sample timeout within 3 s.
  bravo->signal(SIGKILL);
  bravo->wait(5s);
  const double t_off = m.wait([&](const Json& s) { return !online(m, s, "bravo"); }, 6);
  ASSERT_GE(t_off, 0) << "bravo never went offline";
  EXPECT_LE(t_off, 3.0);
  std::cout << "SIGKILLed robot offline after " << t_off << " s\n";
  EXPECT_TRUE(online(m, m.state(), "alpha"));
  // alpha stops cleanly: its writer goes away, offline at once.
  alpha->stop();
  const double t_off2 = m.wait([&](const Json& s) { return !online(m, s, "alpha"); }, 6);
  ASSERT_GE(t_off2, 0);
  EXPECT_LE(t_off2, 3.0);
  std::cout << "SIGTERMed robot offline after " << t_off2 << " s\n";

  const std::string csv = read_file(m.dir / "protocol.csv");
  EXPECT_EQ(csv.rfind("time_utc,game_state,secs_remaining,robot,team,player,event,detail\n", 0), 0u) << csv;
  EXPECT_NE(csv.find(",bravo,5,2,offline,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",bravo,5,2,fall,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",bravo,5,2,penalty,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",alpha,5,1,online,"), std::string::npos) << csv;
  auto summary = m.client().Get("/api/protocol.csv");
  ASSERT_TRUE(summary);
  EXPECT_NE(summary->body.find("\nbravo,5,2,"), std::string::npos) << summary->body;
}

TEST(Monitor, AReplacementRobotTakingAPlayerNumberIsInTheProtocol)
{
  Monitor m;
  auto first = robots({"--robot", "nao_a", "--player", "3"});
  ASSERT_GE(m.wait([&](const Json& s) { return online(m, s, "nao_a"); }, 15), 0);
  first->stop();
  ASSERT_GE(m.wait([&](const Json& s) { return m.robot(s, "nao_a") && !online(m, s, "nao_a"); }, 6), 0);
  auto second = robots({"--robot", "nao_b", "--player", "3"});
  ASSERT_GE(m.wait([&](const Json& s) { return online(m, s, "nao_b"); }, 15), 0);
  const Json s = m.state();
  EXPECT_EQ((*m.robot(s, "nao_b"))["replacements"].num, 1);
  const std::string csv = read_file(m.dir / "protocol.csv");
  EXPECT_NE(csv.find("nao_b,5,3,replacement,replaces nao_a as player 3"), std::string::npos) << csv;
}

TEST(Monitor, SurvivesGarbageNaNTwentyRobotsAndManyPageLoads)
{
  Monitor m;
  auto many = robots({"--count", "20", "--prefix", "r", "--perception"});
  auto junk = robots({"--robot", "junk", "--garbage"});
  auto nan = robots({"--robot", "nanbot", "--nan"});
  ASSERT_GE(m.wait(
                [&](const Json& s) {
                  size_t on = 0;
                  for (const auto& r : s["robots"].arr) on += r["online"].b;
                  return on >= 22 && online(m, s, "nanbot") && online(m, s, "r20");
                },
                40),
            0)
      << [&] {
           std::string names;
           const Json st = m.state();
           for (const auto& r : st["robots"].arr) names += r["name"].str + (r["online"].b ? "+ " : "- ");
           return names;
         }();

  const Json s = m.state();
  const Json& n = *m.robot(s, "nanbot");
  EXPECT_TRUE(n["battery"].is_null());
  EXPECT_TRUE(n["cpu_c"].is_null());
  EXPECT_TRUE(n["load"].is_null());
  EXPECT_TRUE(n["battery_temperature_c"].is_null());
  // The garbage robot (a new garbage name each second): all 32 not-ready names shown, made safe;
  // more names than states shows "?"; its -inf launcher age is no number.
  const Json* junk_row = nullptr;
  for (const auto& r : s["robots"].arr) {
    if (r["not_ready"].arr.size() == 32) junk_row = &r;
  }
  ASSERT_NE(junk_row, nullptr) << "no row with the garbage robot's 32 not-ready processes";
  EXPECT_EQ((*junk_row)["not_ready"][31]["state"].str, "?");
  EXPECT_TRUE((*junk_row)["launcher_age_s"].is_null());
  // Garbage names are shown as safe text: valid UTF-8, no control characters, no raw markup.
  for (const auto& r : s["robots"].arr) {
    for (const std::string* text : {&r["name"].str, &r["version"].str}) {
      for (unsigned char c : *text) EXPECT_GE(c, 0x20) << *text;
    }
    for (const auto& w : r["warning_names"].arr) {
      for (unsigned char c : w.str) EXPECT_GE(c, 0x20);
    }
    for (const auto& p : r["not_ready"].arr) {
      for (const std::string* text : {&p["name"].str, &p["state"].str}) {
        for (unsigned char c : *text) EXPECT_GE(c, 0x20) << *text;
      }
    }
  }
  // The raw body never carries a '<' (a name cannot close a tag).
  auto raw = m.client().Get("/api/state");
  ASSERT_TRUE(raw);
  EXPECT_EQ(raw->body.find('<'), std::string::npos);

  // The page, and its event stream, opened and dropped many times.
  for (int i = 0; i < 40; ++i) {
    auto c = m.client();
    auto page = c.Get("/");
    ASSERT_TRUE(page) << "page load " << i;
    ASSERT_EQ(page->status, 200);
    std::string got;
    c.Get("/events", [&](const char* data, size_t len) {
      got.append(data, len);
      return got.find("\n\n") == std::string::npos;  // stop after the first event
    });
    ASSERT_EQ(got.rfind("event: state\ndata: {", 0), 0u) << "event stream " << i << ": " << got.substr(0, 80);
    Json::parse(got.substr(got.find("data: ") + 6, got.find("\n\n") - got.find("data: ") - 6));
  }
  EXPECT_TRUE(m.proc->running());
  EXPECT_GE(m.state()["robots"].arr.size(), 22u);
}

TEST(Monitor, TextModePrintsTheRobotTable)
{
  auto r = robots({"--robot", "textbot", "--player", "4", "--restarts", "3", "--restarts-window", "1", "--not-ready",
                   "perception:backoff"});
  Process mon({naostack::test::bin("naostack-monitor"), "--text", "--protocol", "/dev/null"});
  const std::string l = mon.next_line_starting("textbot", 15000ms);
  ASSERT_FALSE(l.empty()) << "no table row for textbot";
  EXPECT_NE(l.find("online"), std::string::npos) << l;
  EXPECT_NE(l.find("75%"), std::string::npos) << l;
  EXPECT_NE(l.find("58.5"), std::string::npos) << l;
  EXPECT_NE(l.find(" 3/1 "), std::string::npos) << "restarts since launch / in the window: " << l;
  EXPECT_NE(l.find("not ready: perception(backoff)"), std::string::npos) << l;
}

TEST(Monitor, RejectsABadPortWithAClearMessage)
{
  Process mon({naostack::test::bin("naostack-monitor"), "--port", "70000", "--protocol", "/dev/null"});
  EXPECT_EQ(mon.wait(10s), 1) << mon.err();
}
