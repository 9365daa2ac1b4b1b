// The logger as a real process over DDS (loopback profile): what is published reads back from
// the log intact (cameras as thumbnails, over data-sharing and over SHM), SIGKILL leaves a
// readable file, and a throttled writer drops with exact counters while the DDS side keeps up.
#include <gtest/gtest.h>

#include <csignal>
#include <cstring>
#include <map>
#include <memory>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "nao_reflect.hpp"
#include "services/logger/cdr_image.hpp"
#include "services/logger/log_reader.hpp"
#include "services/logger/thumbnail.hpp"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace std::chrono_literals;
using namespace naostack;
using logger::LogReader;
using logger::Record;

namespace {

// Deserializes a logged record with the generated type (what any consumer would do).
std::unique_ptr<void, void (*)(void*)> decode(const std::string& type, const Record& r)
{
  const auto* info = nao::reflect::find_type(type);
  EXPECT_NE(info, nullptr) << type;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> ts(info->make_type());
  eprosima::fastrtps::rtps::SerializedPayload_t p(r.header.length);
  std::memcpy(p.data, r.cdr, r.header.length);
  p.length = r.header.length;
  std::unique_ptr<void, void (*)(void*)> v(info->create(), info->destroy);
  EXPECT_TRUE(ts->deserialize(&p, v.get()));
  return v;
}

void fill_image(nao::CameraImage& img, uint32_t seed, uint8_t camera)
{
  img.camera(camera);
  img.width(640);
  img.height(480);
  uint32_t x = seed * 2654435761u + 1;
  for (size_t i = 0; i < img.data().size(); i += 4) {
    x = x * 1664525u + 1013904223u;
    std::memcpy(img.data().data() + i, &x, 4);
  }
}

struct LoggerRun {
  test::TempDir dir{"naostack-logger-it"};
  std::string file;
  std::unique_ptr<test::Process> proc;
  explicit LoggerRun(const std::string& extra = "")
  {
    file = (dir / "run.nlog").string();
    dir.write("overlay/logger.yaml", "file: " + file +
                                         "\nbuffer_mb: 32\nflush_interval_s: 0.2\nstats_interval_s: 0.2\n"
                                         "thumbnail:\n  publish_hz: 10\n" +
                                         extra);
    proc = std::make_unique<test::Process>(
        std::vector<std::string>{test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "logger"});
  }
};

template <class T> struct Writer {
  runtime::TopicCounter counter;
  runtime::Publication<T> pub;
  Writer(runtime::Participant& p, const topics::Topic<T>& topic, const char* profile) : pub(p, topic, profile, counter)
  {}
};

}  // namespace

TEST(LoggerProcess, EveryPublishedSampleReadsBackIntactAndCamerasAsThumbnails)
{
  LoggerRun run;
  runtime::Participant p;
  Writer<nao::SensorFrame> sensors(p, topics::sensors, "sensors");
  Writer<nao::FieldBoundary> boundary(p, topics::field_boundary, "realtime");
  Writer<nao::CameraImage> upper(p, topics::camera_upper, "image");       // data-sharing
  Writer<nao::CameraImage> lower(p, topics::camera_lower, "image_copy");  // SHM transport, copied
  runtime::TopicCounter tc;
  std::atomic<int> thumbs{0}, statuses{0};
  std::atomic<bool> status_logging{false};
  std::mutex thumb_mu, status_mu;
  // What the monitor sees: nao/thumbnail and nao/logger_status.
  runtime::Subscription<nao::Thumbnail> thumb_sub(
      p, topics::thumbnail, "logging", tc, thumb_mu,
      [&](const nao::Thumbnail& t, const eprosima::fastdds::dds::SampleInfo&) {
        if (t.width() == 40 && t.height() == 60 && t.pixels().size() == 2400) thumbs++;
      },
      "");
  runtime::Subscription<nao::LoggerStatus> status_sub(
      p, topics::logger_status, "logging", tc, status_mu,
      [&](const nao::LoggerStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        statuses++;
        if (s.logging()) status_logging = true;
      },
      "");
  ASSERT_TRUE(test::wait_until(
      [&] { return sensors.pub.matched() && boundary.pub.matched() && upper.pub.matched() && lower.pub.matched(); },
      20s))
      << run.proc->err();
  // The writer seeing the reader does not mean the reader has matched the writer yet: best
  // effort samples sent in between are lost before they reach the logger. Let discovery settle.
  std::this_thread::sleep_for(1s);

  constexpr uint32_t kN = 100, kFrames = 20;
  std::map<uint32_t, nao::SensorFrame> sent_sensors;
  std::map<uint32_t, nao::FieldBoundary> sent_boundary;
  for (uint32_t i = 1; i <= kN; ++i) {
    nao::SensorFrame s;
    nao::reflect::fill_pattern(s, i);
    s.header().stamp_ns(0);
    sensors.pub.publish(s);
    sent_sensors[s.header().seq()] = s;
    nao::FieldBoundary b;
    nao::reflect::fill_pattern(b, 1000 + i);
    b.header().stamp_ns(0);
    boundary.pub.publish(b);
    sent_boundary[b.header().seq()] = b;
    std::this_thread::sleep_for(3ms);
  }
  auto img = std::make_unique<nao::CameraImage>();
  std::map<std::pair<int, uint64_t>, std::vector<uint16_t>> expected_thumbs;  // (camera, stamp)
  for (uint32_t f = 0; f < kFrames; ++f) {
    for (uint8_t cam = 0; cam < 2; ++cam) {
      fill_image(*img, f * 2 + cam, cam);
      img->header().stamp_ns(0);
      (cam == 0 ? upper : lower).pub.publish(*img);
      std::vector<uint16_t> ref(2400);
      logger::thumbnail_reference(img->data().data(), 1280, 640, 480, 8, 8, ref.data());
      expected_thumbs[{cam, img->header().stamp_ns()}] = ref;
    }
    std::this_thread::sleep_for(40ms);
  }
  EXPECT_TRUE(test::wait_until([&] { return thumbs > 0 && status_logging; }, 5s))
      << "no nao/thumbnail or no nao/logger_status saying logging";
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(run.proc->stop(10s), 0) << run.proc->err();

  LogReader r(run.file);
  EXPECT_FALSE(r.truncated());
  EXPECT_TRUE(r.issues().empty());
  EXPECT_EQ(r.header().idl_hash.size(), 64u);
  EXPECT_NE(r.header().idl_text.find("struct SensorFrame"), std::string::npos);
  std::map<std::string, uint16_t> ids;
  for (size_t i = 0; i < r.header().topics.size(); ++i) ids[r.header().topics[i].name] = static_cast<uint16_t>(i);
  ASSERT_TRUE(ids.count(topics::sensors.name) && ids.count(topics::thumbnail.name) &&
              ids.count(topics::field_boundary.name));
  uint32_t got_sensors = 0, got_boundary = 0, got_thumbs[2] = {0, 0}, full_images = 0;
  r.for_each([&](const Record& rec) {
    const auto& name = r.topic_name(rec.header.topic);
    if (name == topics::sensors.name) {
      auto v = decode("nao::SensorFrame", rec);
      const auto& s = *static_cast<nao::SensorFrame*>(v.get());
      ASSERT_TRUE(sent_sensors.count(s.header().seq()));
      EXPECT_TRUE(s == sent_sensors[s.header().seq()]) << "sensor frame " << s.header().seq() << " differs";
      got_sensors++;
    } else if (name == topics::field_boundary.name) {
      auto v = decode("nao::FieldBoundary", rec);
      const auto& b = *static_cast<nao::FieldBoundary*>(v.get());
      EXPECT_TRUE(b == sent_boundary[b.header().seq()]);
      got_boundary++;
    } else if (name == topics::thumbnail.name) {
      auto v = decode("nao::Thumbnail", rec);
      const auto& t = *static_cast<nao::Thumbnail*>(v.get());
      const auto key = std::make_pair(static_cast<int>(t.camera()), t.image_stamp_ns());
      ASSERT_TRUE(expected_thumbs.count(key)) << "thumbnail of an image never sent";
      EXPECT_EQ(t.pixels(), expected_thumbs[key]);
      EXPECT_EQ(t.pixels().size() * 2 * 128, 614400u);
      got_thumbs[t.camera()]++;
    } else if (name == topics::camera_upper.name || name == topics::camera_lower.name) {
      full_images++;
    }
  });
  EXPECT_EQ(got_sensors, kN);
  EXPECT_EQ(got_boundary, kN);
  EXPECT_EQ(got_thumbs[0], kFrames) << "upper camera over data-sharing";
  EXPECT_EQ(got_thumbs[1], kFrames) << "lower camera over SHM";
  EXPECT_EQ(full_images, 0u);
}

TEST(LoggerProcess, SigkillMidRunLeavesAReadableFile)
{
  LoggerRun run;
  runtime::Participant p;
  Writer<nao::SensorFrame> sensors(p, topics::sensors, "sensors");
  ASSERT_TRUE(test::wait_until([&] { return sensors.pub.matched() > 0; }, 20s)) << run.proc->err();
  std::this_thread::sleep_for(1s);
  std::map<uint32_t, nao::SensorFrame> sent;
  for (uint32_t i = 1; i <= 300; ++i) {
    nao::SensorFrame s;
    nao::reflect::fill_pattern(s, i);
    s.header().stamp_ns(0);
    sensors.pub.publish(s);
    sent[s.header().seq()] = s;
    std::this_thread::sleep_for(5ms);
  }
  run.proc->signal(SIGKILL);
  EXPECT_EQ(run.proc->wait(5s), 128 + SIGKILL);
  LogReader r(run.file);  // must not throw
  uint32_t n = 0;
  r.for_each([&](const Record& rec) {
    if (r.topic_name(rec.header.topic) != topics::sensors.name) return;
    auto v = decode("nao::SensorFrame", rec);
    const auto& s = *static_cast<nao::SensorFrame*>(v.get());
    EXPECT_TRUE(s == sent[s.header().seq()]);
    n++;
  });
  // Blocks are flushed every 0.2 s: all but the last moments are there.
  EXPECT_GT(n, 150u);
  for (const auto& i : r.issues()) EXPECT_NE(i.message.find("file cut"), std::string::npos) << i.message;
}

TEST(LoggerProcess, ThrottledWriterDropsWithExactCountersAndTheDdsSideKeepsUp)
{
  // Full images at 30 Hz into an 4 MB buffer, written at 2 MB/s: the buffer must overflow.
  LoggerRun run("buffer_mb: 4\nthrottle_mbps: 2\nfull_image_hz: 30\ngame_state:\n  gate: false\n");
  runtime::Participant p;
  Writer<nao::CameraImage> upper(p, topics::camera_upper, "image");
  ASSERT_TRUE(test::wait_until([&] { return upper.pub.matched() > 0; }, 20s)) << run.proc->err();
  std::this_thread::sleep_for(1s);
  auto img = std::make_unique<nao::CameraImage>();
  constexpr uint32_t kFrames = 60;
  for (uint32_t f = 0; f < kFrames; ++f) {
    fill_image(*img, f, 0);
    img->header().stamp_ns(0);
    upper.pub.publish(*img);
    std::this_thread::sleep_for(33ms);
  }
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(run.proc->stop(15s), 0) << run.proc->err();
  LogReader r(run.file);
  std::map<std::string, uint64_t> in_file;
  std::vector<logger::TopicCounts> last;
  r.for_each([&](const Record& rec) {
    if (rec.header.topic == logger::kStatsTopic) {
      uint64_t s;
      ASSERT_TRUE(logger::decode_stats(rec.cdr, rec.header.length, s, last));
    } else {
      in_file[r.topic_name(rec.header.topic)]++;
    }
  });
  ASSERT_EQ(last.size(), r.header().topics.size());
  uint64_t dropped = 0;
  for (size_t i = 0; i < last.size(); ++i) {
    const auto& name = r.header().topics[i].name;
    EXPECT_EQ(last[i].received, last[i].logged + last[i].dropped) << name;
    EXPECT_EQ(last[i].logged, in_file[name]) << name << ": every logged record is in the file";
    dropped += last[i].dropped;
  }
  const auto& names = r.header().topics;
  size_t cam = 0, thumb = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].name == topics::camera_upper.name) cam = i;
    if (names[i].name == topics::thumbnail.name) thumb = i;
  }
  EXPECT_GT(last[cam].dropped, 0u) << "the slow disk never filled the buffer";
  EXPECT_GT(last[cam].logged, 0u);
  // The receiving side never waited for the disk: (nearly) every frame got its thumbnail.
  EXPECT_GE(last[thumb].received, kFrames * 9 / 10);
  EXPECT_GT(dropped, 0u);
}

TEST(LoggerProcess, BadConfigIsAClearErrorNamingFileAndKey)
{
  test::TempDir dir("naostack-logger-cfg");
  dir.write("overlay/logger.yaml", "topics: [nao/sensors, nao/nope]\n");
  test::Process p({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "logger"});
  EXPECT_EQ(p.wait(20s), 1);
  EXPECT_NE(p.err().find("logger.yaml"), std::string::npos) << p.err();
  EXPECT_NE(p.err().find("'topics'"), std::string::npos) << p.err();
  EXPECT_NE(p.err().find("nao/nope"), std::string::npos) << p.err();
}

TEST(LoggerProcess, UnwritableLogDirectorySaysSoAndKeepsRunning)
{
  test::TempDir dir("naostack-logger-cfg");
  dir.write("overlay/logger.yaml", "file: /dev/full\nbuffer_mb: 1\n");
  test::Process p({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "logger"});
  runtime::Participant part;
  runtime::TopicCounter tc;
  std::mutex mu;
  std::atomic<bool> saw{false};
  std::string error;
  runtime::Subscription<nao::LoggerStatus> sub(
      part, topics::logger_status, "logging", tc, mu,
      [&](const nao::LoggerStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        if (!s.logging() && std::string(s.error().c_str()).find("ENOSPC") != std::string::npos) saw = true;
      },
      "");
  EXPECT_TRUE(test::wait_until([&] { return saw.load(); }, 20s)) << p.err();
  EXPECT_TRUE(p.running()) << "the logger must keep running without a disk";
  EXPECT_EQ(p.stop(5s), 0) << p.err();
}

TEST(LoggerProcess, GameStateSwitchesLoggingOffAndOn)
{
  LoggerRun run;
  runtime::Participant p;
  Writer<nao::SensorFrame> sensors(p, topics::sensors, "sensors");
  Writer<nao::GameState> game(p, topics::game_state, "latched");
  // Two readers of game/state in the logger: the raw one that logs it, the typed one that gates.
  ASSERT_TRUE(test::wait_until([&] { return sensors.pub.matched() && game.pub.matched() >= 2; }, 20s))
      << run.proc->err();
  std::this_thread::sleep_for(1s);
  // The logger says on nao/logger_status (1 Hz) when the game state has paused it: wait for
  // that instead of guessing how long delivery takes on a loaded machine.
  runtime::TopicCounter tc;
  std::mutex mu;
  std::atomic<int> paused{-1};
  std::atomic<uint64_t> statuses{0};
  runtime::Subscription<nao::LoggerStatus> sub(
      p, topics::logger_status, "logging", tc, mu,
      [&](const nao::LoggerStatus& st, const eprosima::fastdds::dds::SampleInfo&) {
        paused = std::string(st.error().c_str()) == "paused by game state" ? 1 : 0;
        statuses++;
      },
      "");
  auto send_state = [&](uint8_t state) {
    nao::GameState g;
    g.state(state);
    game.pub.publish(g);
    const int want = state == 3 ? 0 : 1;
    const uint64_t seen = statuses.load();
    ASSERT_TRUE(test::wait_until([&] { return statuses.load() > seen + 1 && paused.load() == want; }, 10s))
        << "logger never reported the game state " << int(state);
  };
  auto send_sensors = [&](uint32_t first, uint32_t n) {
    for (uint32_t i = first; i < first + n; ++i) {
      nao::SensorFrame s;
      s.battery_charge(static_cast<float>(i));
      sensors.pub.publish(s);
      std::this_thread::sleep_for(5ms);
    }
  };
  send_state(0);  // initial: not logged
  send_sensors(1000, 30);
  send_state(3);  // playing: logged
  send_sensors(2000, 30);
  send_state(4);  // finished: not logged
  send_sensors(3000, 30);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(run.proc->stop(10s), 0) << run.proc->err();
  LogReader r(run.file);
  uint32_t logged = 0, outside = 0;
  std::vector<std::string> events;
  r.for_each([&](const Record& rec) {
    if (rec.header.topic == logger::kEventTopic) {
      events.emplace_back(reinterpret_cast<const char*>(rec.cdr), rec.header.length);
    } else if (r.topic_name(rec.header.topic) == topics::sensors.name) {
      auto v = decode("nao::SensorFrame", rec);
      const float c = static_cast<nao::SensorFrame*>(v.get())->battery_charge();
      if (c >= 2000 && c < 2030)
        logged++;
      else
        outside++;
    }
  });
  EXPECT_EQ(logged, 30u);
  EXPECT_EQ(outside, 0u) << "samples logged outside ready/set/playing";
  std::string all;
  for (const auto& e : events) all += e + "\n";
  EXPECT_NE(all.find("game state initial: paused"), std::string::npos) << all;
  EXPECT_NE(all.find("game state playing: logging"), std::string::npos) << all;
  EXPECT_NE(all.find("game state finished: paused"), std::string::npos) << all;
}
