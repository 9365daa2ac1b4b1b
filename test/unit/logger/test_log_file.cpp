// Log files: round trip, a cut at every byte offset of the last block, corrupt blocks skipped,
// write errors reported.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "services/logger/crc32c.hpp"
#include "services/logger/log_reader.hpp"
#include "services/logger/log_writer.hpp"
#include "test/support/process.hpp"

using namespace naostack::logger;
namespace fs = std::filesystem;

using naostack::test::TempDir;

namespace {

FileHeader test_header()
{
  FileHeader h;
  h.robot = "nao23";
  h.build = "abc123";
  h.config_hash = "cfg";
  h.idl_hash = "sha";
  h.idl_text = "module nao { struct X { long a; }; };";
  h.start_wall_ns = 1700000000000000000ull;
  h.start_mono_ns = 42;
  h.topics = {{"nao/sensors", "nao::SensorFrame", "realtime"}, {"nao/thumbnail", "nao::Thumbnail", "logging"}};
  return h;
}

std::vector<uint8_t> payload(uint32_t i)
{
  std::vector<uint8_t> p(20 + (i * 97) % 3000);
  std::mt19937 rng(i);
  for (size_t k = 0; k < p.size(); ++k) p[k] = static_cast<uint8_t>(k % 7 == 0 ? rng() : i);
  return p;
}

std::vector<uint8_t> read_all(const fs::path& p)
{
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

// Writes n records in blocks of ~block bytes; returns the file bytes.
std::vector<uint8_t> write_log(const fs::path& file, uint32_t n, size_t block)
{
  LogFileWriter w(block, 1 << 16);
  EXPECT_TRUE(w.open(file.string(), test_header())) << w.error();
  for (uint32_t i = 0; i < n; ++i) {
    const auto p = payload(i);
    RecordHeader h;
    h.topic = static_cast<uint16_t>(i % 2);
    h.length = static_cast<uint32_t>(p.size());
    h.receive_ns = 1000 + i;
    h.source_ns = 5000 + i;
    EXPECT_TRUE(w.add(h, p.data())) << w.error();
  }
  EXPECT_TRUE(w.flush());
  w.close();
  return read_all(file);
}

uint32_t check_records(LogReader& r)
{
  uint32_t i = 0;
  r.for_each([&](const Record& rec) {
    const auto p = payload(i);
    EXPECT_EQ(rec.header.topic, i % 2);
    EXPECT_EQ(rec.header.receive_ns, 1000u + i);
    EXPECT_EQ(rec.header.source_ns, 5000u + i);
    ASSERT_EQ(rec.header.length, p.size());
    EXPECT_EQ(0, std::memcmp(rec.cdr, p.data(), p.size())) << "record " << i;
    ++i;
  });
  return i;
}

}  // namespace

TEST(Crc32c, KnownVectorAndHardwareMatchesPortable)
{
  const char* s = "123456789";
  EXPECT_EQ(crc32c(s, 9), 0xE3069283u);
  EXPECT_EQ(crc32c_portable(s, 9), 0xE3069283u);
  std::vector<uint8_t> big(10007);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 131);
  EXPECT_EQ(crc32c(big.data(), big.size()), crc32c_portable(big.data(), big.size()));
  EXPECT_EQ(crc32c(big.data() + 100, 5000, crc32c(big.data(), 100)), crc32c(big.data(), 5100));
}

TEST(LogFile, EveryRecordReadsBackIntactWithItsHeader)
{
  TempDir d;
  write_log(d.path() / "a.nlog", 500, 16 * 1024);
  LogReader r((d.path() / "a.nlog").string());
  EXPECT_EQ(r.header().robot, "nao23");
  EXPECT_EQ(r.header().idl_text, test_header().idl_text);
  ASSERT_EQ(r.header().topics.size(), 2u);
  EXPECT_EQ(r.header().topics[1].type, "nao::Thumbnail");
  EXPECT_EQ(check_records(r), 500u);
  EXPECT_FALSE(r.truncated());
  EXPECT_TRUE(r.issues().empty());
  EXPECT_GT(r.good_blocks(), 10u);
}

TEST(LogFile, CutAtEveryByteOfTheLastBlockReadsAllCompleteBlocksAndReportsTheCut)
{
  TempDir d;
  const auto bytes = write_log(d.path() / "a.nlog", 60, 8 * 1024);
  // Where the last block starts.
  LogReader full((d.path() / "a.nlog").string());
  uint64_t last_offset = 0;
  uint32_t blocks = 0, records_before_last = 0, total = 0;
  while (full.next_block()) {
    last_offset = full.block_offset();
    records_before_last = total;
    total += static_cast<uint32_t>(full.records().size());
    blocks++;
  }
  ASSERT_GE(blocks, 3u);
  ASSERT_EQ(total, 60u);
  for (uint64_t cut = last_offset; cut < bytes.size(); ++cut) {
    LogReader r(memory_source(bytes.data(), cut));
    const uint32_t n = check_records(r);
    ASSERT_EQ(n, records_before_last) << "cut at " << cut;
    if (cut == last_offset) {
      EXPECT_FALSE(r.truncated());
    } else {
      ASSERT_TRUE(r.truncated()) << "cut at " << cut;
      EXPECT_EQ(r.truncated_bytes(), cut - last_offset);
      ASSERT_EQ(r.issues().size(), 1u);
      EXPECT_NE(r.issues()[0].message.find("file cut at byte " + std::to_string(last_offset)), std::string::npos)
          << r.issues()[0].message;
    }
  }
}

TEST(LogFile, CorruptBlockIsSkippedWithAMessageAndTheRestReads)
{
  TempDir d;
  auto bytes = write_log(d.path() / "a.nlog", 60, 8 * 1024);
  LogReader full(memory_source(bytes.data(), bytes.size()));
  std::vector<std::pair<uint64_t, uint32_t>> blocks;  // offset, records
  while (full.next_block()) blocks.emplace_back(full.block_offset(), static_cast<uint32_t>(full.records().size()));
  ASSERT_GE(blocks.size(), 3u);
  // Flip a payload byte of block 1, and separately the length of block 1.
  for (int mode = 0; mode < 2; ++mode) {
    auto bad = bytes;
    if (mode == 0)
      bad[blocks[1].first + kBlockHeaderBytes + 10] ^= 0x5a;
    else
      bad[blocks[1].first + 5] ^= 0x11;
    LogReader r(memory_source(bad.data(), bad.size()));
    uint32_t n = 0;
    r.for_each([&](const Record&) { ++n; });
    EXPECT_EQ(n, 60u - blocks[1].second) << "mode " << mode;
    EXPECT_EQ(r.skipped_blocks(), 1u);
    EXPECT_FALSE(r.truncated());
    ASSERT_EQ(r.issues().size(), 1u);
    const auto& msg = r.issues()[0].message;
    EXPECT_NE(msg.find("block at byte " + std::to_string(blocks[1].first)), std::string::npos) << msg;
    EXPECT_NE(msg.find("skipped"), std::string::npos) << msg;
    if (mode == 0) {
      EXPECT_NE(msg.find("CRC32C mismatch"), std::string::npos) << msg;
    }
  }
}

TEST(LogFile, BadHeaderIsAClearError)
{
  TempDir d;
  auto bytes = write_log(d.path() / "a.nlog", 3, 1024);
  std::vector<uint8_t> junk(bytes.begin(), bytes.end());
  junk[0] = 'X';
  EXPECT_THROW(LogReader(memory_source(junk.data(), junk.size())), LogError);
  junk = bytes;
  junk[20] ^= 1;
  try {
    LogReader r(memory_source(junk.data(), junk.size()));
    FAIL() << "corrupt header accepted";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("header CRC32C"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LogReader(memory_source(bytes.data(), 10)), LogError);
  EXPECT_THROW(LogReader((d.path() / "missing.nlog").string()), LogError);
}

TEST(LogFile, DiskFullIsReportedWithTheCauseAndNothingCrashes)
{
  LogFileWriter w(4096, 4096);
  // /dev/full accepts open() and fails every write with ENOSPC.
  EXPECT_FALSE(w.open("/dev/full", test_header()));
  EXPECT_FALSE(w.ok());
  EXPECT_NE(w.error().find("ENOSPC"), std::string::npos) << w.error();
  RecordHeader h;
  h.length = 4;
  const uint8_t p[4] = {1, 2, 3, 4};
  EXPECT_FALSE(w.add(h, p) && w.flush());
}

TEST(LogFile, UnwritablePathIsReported)
{
  LogFileWriter w(4096, 4096);
  EXPECT_FALSE(w.open("/nonexistent-dir/x.nlog", test_header()));
  EXPECT_NE(w.error().find("ENOENT"), std::string::npos) << w.error();
}

TEST(LogFile, StatsRecordsRoundTrip)
{
  std::vector<TopicCounts> c = {{10, 2, 8}, {0, 0, 0}, {5, 5, 0}};
  const auto p = encode_stats(77, c);
  uint64_t stamp = 0;
  std::vector<TopicCounts> back;
  ASSERT_TRUE(decode_stats(p.data(), p.size(), stamp, back));
  EXPECT_EQ(stamp, 77u);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].dropped, 5u);
  EXPECT_FALSE(decode_stats(p.data(), p.size() - 1, stamp, back));
}
