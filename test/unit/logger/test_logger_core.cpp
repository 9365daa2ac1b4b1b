// The logger core: what goes in comes out of the file, drops are exact under a slow disk, a
// failing disk stops logging with a message.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include <sys/mount.h>

#include "services/logger/log_reader.hpp"
#include "services/logger/logger_core.hpp"
#include "services/runtime/params.hpp"
#include "test/support/process.hpp"

using namespace naostack::logger;
namespace fs = std::filesystem;

using naostack::test::TempDir;

namespace {

// What the robot runs (config/logger.yaml); each test sets the file and the sizes it needs.
LoggerOptions options()
{
  return options_table().read(naostack::runtime::Params::load(naostack::runtime::config_dir() / "logger.yaml"));
}

FileHeader header2()
{
  FileHeader h;
  h.robot = "test";
  h.topics = {{"a", "nao::SensorFrame", "realtime"}, {"b", "nao::Thumbnail", "logging"}};
  return h;
}

}  // namespace

TEST(LoggerCore, RecordsReachTheFileInOrderWithStatsAndEvents)
{
  TempDir d;
  LoggerOptions o = options();
  o.file = (d.path() / "x.nlog").string();
  o.buffer_mb = 1;  // small, not the robot's 600 MiB
  o.block_kb = 4;   // small blocks: many of them
  o.stats_interval_s = 0.05;
  LoggerCore core(o, header2());
  ASSERT_TRUE(core.start());
  core.log_event("hello", 1);
  for (uint32_t i = 0; i < 1000; ++i) {
    uint8_t p[64];
    std::memset(p, static_cast<int>(i), sizeof p);
    std::memcpy(p, &i, 4);
    ASSERT_TRUE(core.log(static_cast<uint16_t>(i % 2), p, 10 + i % 50, 0, 100 + i, 7));
    if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  core.stop();
  const auto st = core.stats();
  EXPECT_EQ(st.topics[0].logged + st.topics[1].logged, 1000u);
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_TRUE(st.error.empty()) << st.error;
  EXPECT_GT(st.compression_ratio, 1.0);

  LogReader r(o.file);
  uint32_t next = 0, stats = 0, events = 0;
  std::vector<TopicCounts> last;
  r.for_each([&](const Record& rec) {
    if (rec.header.topic == kStatsTopic) {
      uint64_t s;
      ASSERT_TRUE(decode_stats(rec.cdr, rec.header.length, s, last));
      stats++;
      return;
    }
    if (rec.header.topic == kEventTopic) {
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(rec.cdr), rec.header.length), "hello");
      events++;
      return;
    }
    uint32_t id;
    std::memcpy(&id, rec.cdr, 4);
    EXPECT_EQ(id, next);
    EXPECT_EQ(rec.header.length, 10 + next % 50);
    EXPECT_EQ(rec.header.receive_ns, 100 + next);
    EXPECT_EQ(rec.header.source_ns, 7u);
    next++;
  });
  EXPECT_EQ(next, 1000u);
  EXPECT_EQ(events, 1u);
  EXPECT_GE(stats, 2u);
  ASSERT_EQ(last.size(), 2u);
  EXPECT_EQ(last[0].logged + last[1].logged, 1000u);
}

TEST(LoggerCore, ThrottledDiskDropsAreCountedExactlyAndTheProducerNeverWaits)
{
  TempDir d;
  LoggerOptions o = options();
  o.file = (d.path() / "slow.nlog").string();
  o.buffer_mb = 0.25;  // 256 KiB: fills under the slow disk
  o.block_kb = 64;
  o.throttle_mbps = 0.2048;  // 200 KiB/s: far slower than what is offered
  o.flush_interval_s = 0.05;
  LoggerCore core(o, header2());
  ASSERT_TRUE(core.start());
  std::vector<uint8_t> p(4000);
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);  // poorly compressible
  uint64_t ok = 0, refused = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 3000; ++i) {
    std::memcpy(p.data(), &i, 4);
    if (core.log(static_cast<uint16_t>(i % 2), p.data(), static_cast<uint32_t>(p.size()), 0, static_cast<uint64_t>(i),
                 0))
      ok++;
    else
      refused++;
    if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto offered_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(offered_s, 2.0) << "producer was held up by the slow writer";
  EXPECT_GT(refused, 0u);
  auto st = core.stats();
  EXPECT_EQ(st.dropped, refused);
  EXPECT_EQ(st.topics[0].received + st.topics[1].received, 3000u);
  core.stop();
  st = core.stats();
  EXPECT_EQ(st.topics[0].logged + st.topics[1].logged, ok);
  // Every accepted record is in the file, none of the dropped ones.
  LogReader r(o.file);
  uint64_t in_file = 0;
  std::vector<TopicCounts> last;
  r.for_each([&](const Record& rec) {
    if (rec.header.topic == kStatsTopic) {
      uint64_t s;
      decode_stats(rec.cdr, rec.header.length, s, last);
    } else if (rec.header.topic < 2) {
      in_file++;
    }
  });
  EXPECT_EQ(in_file, ok);
  ASSERT_EQ(last.size(), 2u);
  EXPECT_EQ(last[0].dropped + last[1].dropped, refused);
}

TEST(LoggerCore, DiskFullStopsLoggingCleanlyAndSaysWhy)
{
  LoggerOptions o = options();
  o.file = "/dev/full";
  o.buffer_mb = 1.0 / 16;  // 64 KiB, the least allowed
  LoggerCore core(o, header2());
  EXPECT_FALSE(core.start());
  const uint8_t p[8] = {};
  EXPECT_FALSE(core.log(0, p, 8, 0, 1, 0));
  const auto st = core.stats();
  EXPECT_FALSE(st.logging);
  EXPECT_NE(st.error.find("ENOSPC"), std::string::npos) << st.error;
  EXPECT_EQ(st.dropped, 0u);  // not logging is not dropping
  core.stop();
}

// A size-limited disk of its own (tmpfs), made larger later: the log disk full, then free again.
class SmallDisk {
public:
  explicit SmallDisk(const fs::path& dir) : dir_(dir)
  {
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") == 0;
    if (!mounted_) why_ = std::string("cannot mount a 256 KiB tmpfs (needs root): ") + std::strerror(errno);
  }
  ~SmallDisk()
  {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool grow() { return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, "size=16m") == 0; }
  const std::string& unavailable() const { return why_; }

private:
  fs::path dir_;
  bool mounted_ = false;
  std::string why_;
};

TEST(LoggerCore, DiskFullWhileLoggingKeepsTheRecordsAndWritesThemOnceThereIsSpace)
{
  TempDir d;
  SmallDisk disk(d.path());
  if (!disk.unavailable().empty()) GTEST_SKIP() << disk.unavailable();
  LoggerOptions o = options();
  o.file = (d.path() / "full.nlog").string();
  o.buffer_mb = 4;  // far more than the disk holds
  o.block_kb = 16;
  o.flush_interval_s = 0.05;
  o.sync_interval_s = 0;
  LoggerCore core(o, header2());
  ASSERT_TRUE(core.start());
  std::vector<uint8_t> p(2000);
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);  // poorly compressible
  auto log = [&](uint32_t i) {
    std::memcpy(p.data(), &i, 4);
    return core.log(static_cast<uint16_t>(i % 2), p.data(), static_cast<uint32_t>(p.size()), 0, i, 0);
  };
  // Until the disk is full (256 KiB of ~2 KiB records), then as many again while it is.
  uint32_t n = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (core.stats().error.empty() && std::chrono::steady_clock::now() < deadline) {
    ASSERT_TRUE(log(n++));
    if (n % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  auto st = core.stats();
  ASSERT_NE(st.error.find("ENOSPC"), std::string::npos) << "the disk never filled: " << st.error;
  EXPECT_NE(st.error.find("retrying"), std::string::npos) << st.error;
  EXPECT_FALSE(st.logging);
  const uint32_t at_full = n;
  for (uint32_t k = 0; k < at_full; ++k) ASSERT_TRUE(log(n++)) << "record " << n << " refused while the disk is full";
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // at least one retry, still full
  st = core.stats();
  EXPECT_FALSE(st.error.empty());
  EXPECT_EQ(st.dropped, 0u);

  ASSERT_TRUE(disk.grow()) << std::strerror(errno);
  while (!core.stats().error.empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  st = core.stats();
  EXPECT_TRUE(st.error.empty()) << "still failing after space came back: " << st.error;
  EXPECT_TRUE(st.logging);
  for (uint32_t k = 0; k < 50; ++k) ASSERT_TRUE(log(n++));
  core.stop();
  st = core.stats();
  EXPECT_TRUE(st.error.empty()) << st.error;
  EXPECT_EQ(st.dropped, 0u);

  // Every record, in order, and the file whole: no partial block from the full disk.
  LogReader r(o.file);
  uint32_t next = 0;
  r.for_each([&](const Record& rec) {
    if (rec.header.topic >= 2) return;
    uint32_t id;
    std::memcpy(&id, rec.cdr, 4);
    EXPECT_EQ(id, next);
    next++;
  });
  EXPECT_EQ(next, n);
  EXPECT_TRUE(r.issues().empty()) << r.issues().front().message;
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(r.skipped_blocks(), 0u);
}

TEST(LoggerCore, DisabledByGameStateLogsNothingAndCountsNoDrops)
{
  TempDir d;
  LoggerOptions o = options();
  o.file = (d.path() / "g.nlog").string();
  o.buffer_mb = 1.0 / 16;  // 64 KiB, the least allowed
  LoggerCore core(o, header2());
  ASSERT_TRUE(core.start());
  const uint8_t p[8] = {};
  core.set_enabled(false);
  EXPECT_FALSE(core.log(0, p, 8, 0, 1, 0));
  core.set_enabled(true);
  EXPECT_TRUE(core.log(0, p, 8, 0, 2, 0));
  core.stop();
  const auto st = core.stats();
  EXPECT_EQ(st.topics[0].received, 1u);
  EXPECT_EQ(st.topics[0].logged, 1u);
  EXPECT_EQ(st.dropped, 0u);
}
