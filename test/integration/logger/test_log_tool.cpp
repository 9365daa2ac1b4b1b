// naostack-log on a log made here: info, export with overlays, MCAP structure, replay on DDS.
#include <gtest/gtest.h>

#include <zstd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "naoPubSubTypes.h"
#include "nao_reflect.hpp"
#include "services/logger/cdr_image.hpp"
#include "services/logger/logger_core.hpp"
#include "services/logger/thumbnail.hpp"
#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace std::chrono_literals;
using namespace naostack;
namespace fs = std::filesystem;

namespace {

template <class T, class PS> std::vector<uint8_t> cdr(T& v)
{
  PS ps;
  eprosima::fastrtps::rtps::SerializedPayload_t p(ps.m_typeSize);
  EXPECT_TRUE(ps.serialize(&v, &p));
  return std::vector<uint8_t>(p.data, p.data + p.length);
}

constexpr uint32_t kSensors = 200, kFrames = 12;

// 2 s of a robot: sensors at 100 Hz, thumbnails with a field boundary and an obstacle each.
std::string make_log(const test::TempDir& dir)
{
  logger::FileHeader h;
  h.robot = "replaybot";
  h.build = "test";
  h.topics = {{topics::sensors.name, "nao::SensorFrame", "logging"},
              {topics::thumbnail.name, "nao::Thumbnail", "logging"},
              {topics::field_boundary.name, "nao::FieldBoundary", "logging"},
              {topics::visual_obstacles.name, "nao::VisualObstacles", "logging"}};
  // config/logger.yaml's options, with a smaller buffer and blocks (a short log, several blocks).
  logger::LoggerOptions o = logger::options_table().read(runtime::Params::load(runtime::config_dir() / "logger.yaml"));
  o.file = (dir / "tool.nlog").string();
  o.buffer_mb = 8;
  o.block_kb = 32;
  logger::LoggerCore core(o, h);
  EXPECT_TRUE(core.start());
  const uint64_t t0 = 1'000'000'000;
  std::vector<uint16_t> px(2400);
  for (uint32_t i = 0; i < kSensors; ++i) {
    nao::SensorFrame s;
    nao::reflect::fill_pattern(s, i);
    s.header().seq(i + 1);
    const auto b = cdr<nao::SensorFrame, nao::SensorFramePubSubType>(s);
    const uint64_t t = t0 + i * 10'000'000ull;
    EXPECT_TRUE(core.log(0, b.data(), static_cast<uint32_t>(b.size()), 0, t, 0));
    if (i % (kSensors / kFrames) == 0 && i / (kSensors / kFrames) < kFrames) {
      for (size_t k = 0; k < px.size(); ++k) px[k] = logger::pack655(static_cast<unsigned>(40 + k % 40 * 5), 100, 90);
      logger::ThumbnailMeta m{t, i, t, 0, 40, 60};
      std::vector<uint8_t> tb(logger::thumbnail_cdr_bytes(px.size()));
      logger::write_thumbnail_cdr(tb.data(), tb.size(), m, px.data(), px.size());
      EXPECT_TRUE(core.log(1, tb.data(), static_cast<uint32_t>(tb.size()), 0, t, 0));
      nao::FieldBoundary fb;
      fb.image_stamp_ns(t);
      fb.camera(0);
      fb.valid(true);
      for (int x = 0; x <= 640; x += 80) {
        nao::Point2 p;
        p.x(static_cast<float>(x));
        p.y(static_cast<float>(200 + x / 10));
        fb.hull_image().push_back(p);
      }
      const auto fbb = cdr<nao::FieldBoundary, nao::FieldBoundaryPubSubType>(fb);
      EXPECT_TRUE(core.log(2, fbb.data(), static_cast<uint32_t>(fbb.size()), 0, t + 1000, 0));
      nao::VisualObstacles vo;
      vo.image_stamp_ns(t);
      vo.camera(0);
      nao::VisualObstacle ob;
      ob.foot_image().x(320);
      ob.foot_image().y(400);
      ob.width_m(0.4f);
      vo.obstacles().push_back(ob);
      const auto vob = cdr<nao::VisualObstacles, nao::VisualObstaclesPubSubType>(vo);
      EXPECT_TRUE(core.log(3, vob.data(), static_cast<uint32_t>(vob.size()), 0, t + 2000, 0));
    }
  }
  core.stop();
  return o.file;
}

template <class T> T get(const std::vector<uint8_t>& b, size_t off)
{
  T v;
  std::memcpy(&v, b.data() + off, sizeof v);
  return v;
}

}  // namespace

TEST(LogTool, InfoReportsTopicsCountsRatesAndNoDamage)
{
  test::TempDir dir("naostack-logtool");
  const auto file = make_log(dir);
  test::Process p({test::bin("naostack-log"), "info", file});
  ASSERT_EQ(p.wait(30s), 0) << p.err();
  const auto out = p.out();
  EXPECT_NE(out.find("robot:       replaybot"), std::string::npos) << out;
  EXPECT_NE(out.find("nao/sensors"), std::string::npos) << out;
  EXPECT_NE(out.find(" 200 "), std::string::npos) << "sensor count\n" << out;
  EXPECT_NE(out.find("100.0"), std::string::npos) << "sensor rate\n" << out;
  EXPECT_NE(out.find("drops:       0"), std::string::npos) << out;
  EXPECT_NE(out.find("damage:      none"), std::string::npos) << out;
  // A cut file says so.
  fs::resize_file(file, fs::file_size(file) - 100);
  test::Process cut({test::bin("naostack-log"), "info", file});
  ASSERT_EQ(cut.wait(30s), 0) << cut.err();
  EXPECT_NE(cut.err().find("file cut at byte"), std::string::npos) << cut.err();
  test::Process bad({test::bin("naostack-log"), "info", (dir / "nope.nlog").string()});
  EXPECT_EQ(bad.wait(30s), 1);
  EXPECT_NE(bad.err().find("cannot open"), std::string::npos) << bad.err();
}

TEST(LogTool, ExportWritesOneFramePerThumbnailWithOverlaysAndAVideo)
{
  test::TempDir dir("naostack-logtool");
  const auto file = make_log(dir);
  test::Process p({test::bin("naostack-log"), "export", file, "--out", (dir / "png").string(), "--video",
                   (dir / "v.avi").string()});
  ASSERT_EQ(p.wait(60s), 0) << p.err();
  EXPECT_NE(p.out().find("exported 12 frames (12 with perception overlays)"), std::string::npos) << p.out();
  size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "png")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, kFrames);
  EXPECT_GT(fs::file_size(dir / "v.avi"), 10000u);
  // The PNG is 640x480 (the thumbnail at the camera's aspect): check the IHDR.
  std::ifstream f(dir / "png" / "upper_000000.png", std::ios::binary);
  std::vector<uint8_t> b(std::istreambuf_iterator<char>(f), {});
  ASSERT_GT(b.size(), 24u);
  EXPECT_EQ((b[16] << 24 | b[17] << 16 | b[18] << 8 | b[19]), 640);
  EXPECT_EQ((b[20] << 24 | b[21] << 16 | b[22] << 8 | b[23]), 480);
  if (const char* keep = std::getenv("NAOSTACK_KEEP_EXPORT")) {  // to look at the frames by eye
    fs::copy(dir / "png" / "upper_000000.png", fs::path(keep) / "upper_000000.png",
             fs::copy_options::overwrite_existing);
  }
}

TEST(LogTool, McapHasEveryMessageInZstdChunksWithIndexesAndSummary)
{
  test::TempDir dir("naostack-logtool");
  const auto file = make_log(dir);
  for (const std::string comp : {"zstd", "none"}) {
    const auto out = (dir / ("x_" + comp + ".mcap")).string();
    test::Process p({test::bin("naostack-log"), "mcap", file, out, "--compression", comp, "--chunk-kb", "64"});
    ASSERT_EQ(p.wait(60s), 0) << p.err();
    std::ifstream f(out, std::ios::binary);
    std::vector<uint8_t> b(std::istreambuf_iterator<char>(f), {});
    const uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
    ASSERT_GT(b.size(), 100u);
    EXPECT_EQ(0, std::memcmp(b.data(), magic, 8));
    EXPECT_EQ(0, std::memcmp(b.data() + b.size() - 8, magic, 8));
    // Walk every record; open the chunks and count messages per channel.
    size_t off = 8, chunks = 0, chunk_indexes = 0, schemas = 0;
    std::map<uint16_t, size_t> messages;
    uint64_t stats_messages = 0;
    bool footer = false;
    while (off + 9 <= b.size() - 8) {
      const uint8_t op = b[off];
      const uint64_t len = get<uint64_t>(b, off + 1);
      ASSERT_LE(off + 9 + len, b.size()) << "record runs past the end";
      const size_t body = off + 9;
      if (op == 0x03) schemas++;
      if (op == 0x06) {
        chunks++;
        const uint64_t usize = get<uint64_t>(b, body + 16);
        const uint32_t clen = get<uint32_t>(b, body + 28);
        const std::string c(reinterpret_cast<const char*>(b.data() + body + 32), clen);
        EXPECT_EQ(c, comp == "zstd" ? "zstd" : "");
        const size_t rec_off = body + 32 + clen;
        const uint64_t rlen = get<uint64_t>(b, rec_off);
        std::vector<uint8_t> u(usize);
        if (c == "zstd") {
          ASSERT_EQ(ZSTD_decompress(u.data(), u.size(), b.data() + rec_off + 8, rlen), usize);
        } else {
          ASSERT_EQ(rlen, usize);
          std::memcpy(u.data(), b.data() + rec_off + 8, usize);
        }
        size_t k = 0;
        while (k < u.size()) {
          ASSERT_EQ(u[k], 0x05) << "only messages in chunks";
          const uint64_t ml = get<uint64_t>(u, k + 1);
          messages[get<uint16_t>(u, k + 9)]++;
          k += 9 + ml;
        }
        EXPECT_EQ(k, u.size());
      }
      if (op == 0x08) chunk_indexes++;
      if (op == 0x0B) stats_messages = get<uint64_t>(b, body);
      if (op == 0x02) footer = true;
      off = body + len;
    }
    EXPECT_TRUE(footer);
    EXPECT_EQ(off, b.size() - 8);
    EXPECT_GT(chunks, 1u);
    EXPECT_EQ(chunk_indexes, chunks);
    EXPECT_EQ(schemas, 2u * 4u) << "4 types in the data section and again in the summary";
    EXPECT_EQ(messages[0], kSensors);
    EXPECT_EQ(messages[1], kFrames);
    EXPECT_EQ(stats_messages, kSensors + 3 * kFrames);
  }
}

TEST(LogTool, ReplayPublishesEverySampleAtTheLoggedPace)
{
  test::TempDir dir("naostack-logtool");
  const auto file = make_log(dir);
  runtime::ParticipantOptions po;
  po.robot = "replaybot";
  runtime::Participant p(po);
  runtime::TopicCounter tc;
  std::mutex mu;
  std::map<uint32_t, nao::SensorFrame> got;
  std::vector<std::chrono::steady_clock::time_point> arrivals;
  runtime::Subscription<nao::SensorFrame> sub(
      p, topics::sensors, "logging", tc, mu,
      [&](const nao::SensorFrame& s, const eprosima::fastdds::dds::SampleInfo&) {
        got[s.header().seq()] = s;
        arrivals.push_back(std::chrono::steady_clock::now());
      },
      "");
  // 2 s of log at 2x: about 1 s.
  test::Process rp({test::bin("naostack-log"), "replay", file, "--rate", "2", "--wait", "2"});
  ASSERT_EQ(rp.wait(60s), 0) << rp.err();
  std::this_thread::sleep_for(300ms);
  std::lock_guard lock(mu);
  // Best effort on a shared, loaded machine may lose a sample now and then (seen: 3 of 200 at
  // load 15); more than 2 % is a bug.
  std::string missing;
  for (uint32_t q = 1; q <= kSensors; ++q) {
    if (!got.count(q)) missing += " " + std::to_string(q);
  }
  ASSERT_GE(got.size(), kSensors * 98 / 100) << "missing:" << missing << "\n" << rp.out() << rp.err();
  EXPECT_NE(rp.out().find("replayed " + std::to_string(kSensors + 3 * kFrames) + " samples"), std::string::npos)
      << rp.out();
  for (const auto& [seq, frame] : got) {
    nao::SensorFrame s;
    nao::reflect::fill_pattern(s, seq - 1);
    s.header().seq(seq);
    EXPECT_TRUE(frame == s) << "sample " << seq;
  }
  const double span = std::chrono::duration<double>(arrivals.back() - arrivals.front()).count();
  EXPECT_GT(span, 0.75) << "replay ignored the logged timing";
  EXPECT_LT(span, 2.5);
}
