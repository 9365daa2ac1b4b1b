// The Foxglove bridge (issue 21 acceptance), driven by Foxglove's own npm client and decoders
// (foxglove_check.mjs: @foxglove/ws-protocol, @foxglove/omgidl-serialization, @foxglove/schemas)
// against real DDS publishers on the loopback profile: naostack-sim (cameras, ground truth) and
// naostack-sim-robots (health, thumbnails, boundary, obstacles), each a robot partition of its own.
//   live:    channels with schemas, health decoded into the values published, foxglove.* messages
//            valid against Foxglove's schemas, a client that never reads does not slow another,
//            a robot's channels go when it does; also through naostack-monitor --foxglove.
//   replay:  a log made here, every record in order, pause, seek, its foxglove.* scene.
// node and the npm packages (npm ci in this folder, as scripts/test.sh does) are required: without
// them these tests fail and say so; they never skip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "nao.h"
#include "nao_reflect.hpp"
#include "services/logger/idl_text.hpp"
#include "services/logger/log_writer.hpp"
#include "test/integration/monitor/mini_json.hpp"
#include "test/support/process.hpp"

using naostack::test::Process;
using naostack::testing::Json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const fs::path kCheckDir = NAOSTACK_FOXGLOVE_CHECK_DIR;

// node and the check's npm packages, or why not (the test fails with that).
std::string missing_node()
{
  if (!fs::exists("/usr/bin/node") && !fs::exists("/usr/local/bin/node"))
    return "node is not installed (scripts/packages.txt: nodejs)";
  for (const char* p : {"@foxglove/ws-protocol", "@foxglove/omgidl-serialization", "@foxglove/omgidl-parser",
                        "@foxglove/schemas", "ajv", "ws"}) {
    if (!fs::exists(kCheckDir / "node_modules" / p / "package.json"))
      return std::string(p) + " is not installed: run `npm ci` in " + kCheckDir.string() + " (scripts/test.sh does)";
  }
  return "";
}

std::string node()
{
  return fs::exists("/usr/bin/node") ? "/usr/bin/node" : "/usr/local/bin/node";
}

Json json_after(const std::string& line, const std::string& prefix)
{
  if (line.rfind(prefix, 0) != 0) throw std::runtime_error("expected a line '" + prefix + "...', got '" + line + "'");
  return Json::parse(line.substr(prefix.size()));
}

// Starts a bridge process and returns its ws:// URL from its "listening" line.
std::string url_of(Process& p, const std::string& prefix = "listening ws://")
{
  const std::string line = p.next_line_starting("listening ws://", 20000ms);
  if (line.empty()) return "";
  const auto end = line.find(' ', prefix.size());
  return "ws://" + line.substr(prefix.size(), end - prefix.size());
}

}  // namespace

TEST(Foxglove, LiveChannelsDecodeValidateKeepTheirRateBesideAStalledClientAndGoWithTheRobot)
{
  const std::string why = missing_node();
  ASSERT_TRUE(why.empty()) << why;
  Process robots({naostack::test::bin("naostack-sim-robots"), "--robot", "alice", "--perception"});
  Process sim({naostack::test::bin("naostack-sim"), "--no-lola", "--robot", "simbot"});
  ASSERT_EQ(robots.next_line_starting("ready", 20000ms), "ready");
  Process bridge({naostack::test::bin("naostack-foxglove"), "--port", "0"});
  const std::string url = url_of(bridge);
  ASSERT_FALSE(url.empty()) << bridge.err();

  Process check({node(), (kCheckDir / "foxglove_check.mjs").string(), "live", url, "alice", "simbot"}, {},
                {.feed_stdin = true});
  const std::string channels = check.next_line_starting("CHANNELS ", 60000ms);
  ASSERT_FALSE(channels.empty()) << check.out() << check.err();
  const Json c = json_after(channels, "CHANNELS ");
  EXPECT_GE(c["cdr"].num, 10) << channels;  // alice: 6 topics, simbot: cameras, truth, odometry, ...
  EXPECT_EQ(c["robots"].arr.size(), 2u) << channels;

  // The values naostack-sim-robots published (test/integration/monitor/sim_robots.cpp).
  const std::string health = check.next_line_starting("HEALTH ", 20000ms);
  ASSERT_FALSE(health.empty()) << check.out();
  const Json h = json_after(health, "HEALTH ");
  EXPECT_EQ(h["robot_name"].str, "alice");
  EXPECT_EQ(h["player"].num, 1);
  EXPECT_EQ(h["team"].num, 5);
  EXPECT_FLOAT_EQ(static_cast<float>(h["battery"].num), 0.75f);
  EXPECT_FLOAT_EQ(static_cast<float>(h["cpu"].num), 58.5f);
  EXPECT_EQ(h["joint0"].num, 35);
  EXPECT_EQ(h["joint24"].num, 59);
  EXPECT_EQ(h["topic0"].str, "hal_nao:nao/sensors");

  const std::string fox = check.next_line_starting("FOXGLOVE ", 30000ms);
  ASSERT_FALSE(fox.empty()) << check.out();
  const Json f = json_after(fox, "FOXGLOVE ");
  const Json& thumb = f["alice/foxglove/upper/thumbnail"];
  EXPECT_EQ(thumb["width"].num, 80);  // 40x60 thumbnail pixels, each shown twice as wide
  EXPECT_EQ(thumb["height"].num, 60);
  EXPECT_EQ(thumb["encoding"].str, "rgb8");
  const Json& image = f["simbot/foxglove/upper/image"];
  EXPECT_EQ(image["width"].num, 640);
  EXPECT_EQ(image["height"].num, 480);
  EXPECT_EQ(image["encoding"].str, "yuyv");
  EXPECT_EQ(image["bytes"].num, 614400);
  const Json& ann = f["alice/foxglove/upper/annotations"];
  EXPECT_EQ(ann["schema"].str, "foxglove.ImageAnnotations");
  EXPECT_GE(ann["circles"].num, 1) << fox;         // the visual obstacles' feet
  ASSERT_EQ(ann["points"].arr.size(), 2u) << fox;  // hull and spots of the boundary
  EXPECT_GE(ann["points"][0].num, 2) << fox;
  EXPECT_EQ(f["alice/foxglove/obstacles"]["frame"].str, "alice");
  EXPECT_GE(f["alice/foxglove/obstacles"]["cylinders"].num, 1) << fox;
  EXPECT_EQ(f["simbot/foxglove/ground_truth"]["frame"].str, "field");
  EXPECT_EQ(f["simbot/foxglove/ground_truth"]["spheres"].num, 1) << fox;  // the ball

  // The camera at client A alone and beside a client that subscribed to every cdr channel and
  // never reads. On two shared cores the simulator's own frame rate moves with the load, so A's
  // rate is taken relative to what the simulator published in the same window (header seq).
  const std::string rate = check.next_line_starting("RATE ", 60000ms);
  ASSERT_FALSE(rate.empty()) << check.out();
  const Json r = json_after(rate, "RATE ");
  const Json& alone = r["alone"];
  const Json& with_b = r["withB"];
  ASSERT_GT(alone["published"].num, 50) << rate;
  ASSERT_GT(with_b["published"].num, 50) << rate;
  const double share_alone = alone["received"].num / alone["published"].num;
  const double share_with_b = with_b["received"].num / with_b["published"].num;
  EXPECT_GE(share_alone, 0.95) << rate;
  EXPECT_GE(share_with_b, 0.95 * share_alone) << rate;
  std::cout << "camera at A: " << rate << "\n";

  ASSERT_EQ(check.next_line_starting("STOP_ROBOT", 10000ms), "STOP_ROBOT");
  robots.stop();
  check.write_line("stopped");
  const std::string removed = check.next_line_starting("REMOVED ", 30000ms);
  ASSERT_FALSE(removed.empty()) << check.out();
  const Json rm = json_after(removed, "REMOVED ");
  EXPECT_GE(rm["removed"].num, 10) << removed;      // every channel of alice
  EXPECT_GE(rm["sim_channels"].num, 5) << removed;  // simbot's stay
  EXPECT_LE(rm["s"].num, 5) << removed;
  EXPECT_EQ(check.next_line_starting("ERRORS ", 5000ms), "ERRORS []");
  EXPECT_EQ(check.next_line_starting("DONE", 10000ms), "DONE");
  EXPECT_EQ(check.wait(10s), 0) << check.out() << check.err();

  // The stalled client went latest-only: the bridge counted what it dropped for it.
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
  const std::string out = bridge.out();
  const auto brace = out.rfind("{\"clients\"");
  ASSERT_NE(brace, std::string::npos) << out;
  const Json stats = Json::parse(out.substr(brace, out.find('\n', brace) - brace));
  EXPECT_GT(stats["frames_dropped"].num, 0) << out;
  EXPECT_EQ(stats["malformed"].num, 0) << out;
}

TEST(Foxglove, TheMonitorServesEveryRobotsTopicsWithFoxglovePort)
{
  const std::string why = missing_node();
  ASSERT_TRUE(why.empty()) << why;
  const naostack::test::TempDir dir("naostack-foxglove-monitor");
  const int port = naostack::test::free_port();
  Process robots({naostack::test::bin("naostack-sim-robots"), "--robot", "bob", "--robot", "carol", "--perception"});
  ASSERT_EQ(robots.next_line_starting("ready", 20000ms), "ready");
  Process monitor({naostack::test::bin("naostack-monitor"), "--port", std::to_string(naostack::test::free_port()),
                   "--protocol", (dir / "protocol.csv").string(), "--foxglove", std::to_string(port)});
  Process check({node(), (kCheckDir / "foxglove_check.mjs").string(), "channels",
                 "ws://127.0.0.1:" + std::to_string(port), "bob/team/health", "carol/team/health",
                 "bob/foxglove/upper/thumbnail", "carol/foxglove/obstacles"});
  const std::string line = check.next_line_starting("HAVE ", 40000ms);
  EXPECT_FALSE(line.empty()) << check.out() << check.err() << monitor.err();
  EXPECT_EQ(check.wait(10s), 0) << check.out();
  EXPECT_TRUE(monitor.running()) << monitor.err();
}

namespace {

// The CDR of a sample of a naostack type (as DDS would send it).
template <class T> std::vector<uint8_t> cdr(const std::string& type, T& sample)
{
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> ts(nao::reflect::find_type(type)->make_type());
  eprosima::fastrtps::rtps::SerializedPayload_t p(ts->getSerializedSizeProvider(&sample)());
  if (!ts->serialize(&sample, &p)) throw std::runtime_error("cannot serialize a " + type);
  return {p.data, p.data + p.length};
}

}  // namespace

TEST(Foxglove, ReplayDeliversEveryRecordInOrderPausesAndSeeks)
{
  const std::string why = missing_node();
  ASSERT_TRUE(why.empty()) << why;
  const naostack::test::TempDir dir("naostack-foxglove-replay");
  const std::string file = (dir / "game.nlog").string();
  naostack::logger::FileHeader fh;
  fh.robot = "replaybot";
  fh.idl_text = naostack::logger::idl_text();
  fh.start_wall_ns = 1767225600000000000ull;  // 2026-01-01
  fh.start_mono_ns = 5000000000ull;
  fh.topics = {{"team/health", "nao::RobotHealth", "health"}, {"nao/obstacle_model", "nao::ObstacleModel", "realtime"}};
  naostack::logger::LogFileWriter w(64 * 1024, 1 << 20);
  ASSERT_TRUE(w.open(file, fh)) << w.error();
  // 200 records 10 ms apart, alternating topics, and one logger event the player must not send.
  std::ostringstream expected;
  expected << "{\"robot\":\"replaybot\",\"topics\":[\"team/health\",\"nao/obstacle_model\"],\"records\":[";
  const int n = 200;
  uint64_t first = 0, last = 0;
  for (int i = 0; i < n; ++i) {
    naostack::logger::RecordHeader rh;
    rh.topic = static_cast<uint16_t>(i % 2);
    rh.receive_ns = fh.start_mono_ns + 100000000ull + static_cast<uint64_t>(i) * 10000000ull;
    std::vector<uint8_t> bytes;
    if (rh.topic == 0) {
      nao::RobotHealth s;
      s.header().seq(static_cast<uint32_t>(i));
      s.robot_name("replaybot");
      bytes = cdr("nao::RobotHealth", s);
    } else {
      nao::ObstacleModel s;
      s.header().seq(static_cast<uint32_t>(i));
      nao::TrackedObstacle o;
      o.position_m().x(1.5f);
      s.obstacles().push_back(o);
      bytes = cdr("nao::ObstacleModel", s);
    }
    rh.length = static_cast<uint32_t>(bytes.size());
    ASSERT_TRUE(w.add(rh, bytes.data())) << w.error();
    const uint64_t t = fh.start_wall_ns + (rh.receive_ns - fh.start_mono_ns);
    if (i == 0) first = t;
    last = t;
    expected << (i ? "," : "") << "[\"" << fh.topics[rh.topic].name << "\"," << i << ",\"" << t << "\"]";
    if (i == 77) {
      naostack::logger::RecordHeader ev;
      ev.topic = naostack::logger::kEventTopic;
      ev.receive_ns = rh.receive_ns + 1;
      const std::string text = "logging on";
      ev.length = static_cast<uint32_t>(text.size());
      ASSERT_TRUE(w.add(ev, reinterpret_cast<const uint8_t*>(text.data())));
    }
    if (i % 50 == 49) {
      ASSERT_TRUE(w.flush());  // several blocks
    }
  }
  w.close();
  expected << "],\"start_ns\":\"" << first << "\",\"end_ns\":\"" << last << "\"}";

  Process bridge({naostack::test::bin("naostack-foxglove"), "--port", "0", "--log", file});
  const std::string url = url_of(bridge);
  ASSERT_FALSE(url.empty()) << bridge.err();
  Process check({node(), (kCheckDir / "foxglove_check.mjs").string(), "replay", url, expected.str()});
  const std::string line = check.next_line_starting("REPLAY ", 90000ms);
  ASSERT_FALSE(line.empty()) << check.out() << check.err();
  const Json r = json_after(line, "REPLAY ");
  EXPECT_EQ(r["received"].num, n) << line;
  EXPECT_TRUE(r["in_order"].b) << line;  // topic, seq and timestamp of every record, in order
  EXPECT_EQ(r["paused_status"].num, 1) << line;
  EXPECT_EQ(r["during_pause"].num, 0) << line;
  EXPECT_GE(r["time_messages"].num, n) << line;
  EXPECT_EQ(r["after_seek"].num, r["expected_after_seek"].num) << line;
  EXPECT_TRUE(r["seek_in_order"].b) << line;
  EXPECT_TRUE(r["seek_state"]["didSeek"].b) << line;
  EXPECT_EQ(r["seek_state"]["currentNs"].str, r["seek_ns"].str) << line;
  EXPECT_EQ(r["scenes"].num, n / 2) << line;  // a foxglove.SceneUpdate per obstacle model record
  EXPECT_EQ(r["scene_cylinders"].num, 1) << line;
  EXPECT_EQ(r["errors"].arr.size(), 0u) << line;
  EXPECT_EQ(check.next_line_starting("DONE", 10000ms), "DONE");
  EXPECT_EQ(check.wait(10s), 0) << check.out();
}
