// The naostack log file format (docs/log_format.md): a header, then self-checking blocks.
//
//   file   := FileHeader Block*
//   Block  := BlockHeader (40 bytes) payload[compressed_bytes]     (payload: Snappy of records)
//   record := RecordHeader (24 bytes) cdr[length]                   (no padding between records)
//
// A block is written with one write() and carries its length and CRC32C, so a file cut
// anywhere (power loss, SIGKILL) reads back up to its last complete block. All integers are
// little-endian.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace naostack::logger {

inline constexpr char kFileMagic[8] = {'N', 'A', 'O', 'S', 'T', 'L', 'O', 'G'};
inline constexpr uint32_t kFormatVersion = 1;
inline constexpr uint32_t kBlockMagic = 0x4B4C424Eu;  // "NBLK"
inline constexpr uint32_t kBlockHeaderBytes = 40;
inline constexpr uint32_t kRecordHeaderBytes = 24;
// Sanity bounds a reader applies before trusting a length (a corrupt length must not make it
// allocate gigabytes).
inline constexpr uint32_t kMaxBlockBytes = 64u << 20;
inline constexpr uint32_t kMaxHeaderBytes = 16u << 20;

// Topic ids 0.. index the header's topic table; these are the logger's own records.
inline constexpr uint16_t kStatsTopic = 0xFFFF;  // payload: LogStats
inline constexpr uint16_t kEventTopic = 0xFFFE;  // payload: UTF-8 text (logging on/off, errors)

// Record flags.
inline constexpr uint16_t kFlagFullImage = 1;  // a full camera image (else thumbnails are logged)

struct TopicInfo {
  std::string name;     // "nao/sensors"
  std::string type;     // "nao::SensorFrame"
  std::string profile;  // QoS profile it was read with
};

struct FileHeader {
  uint32_t version = kFormatVersion;
  std::string robot;
  std::string build;           // software version (git hash)
  std::string config_hash;     // hash of the logger's parameters
  std::string idl_hash;        // SHA-256 of idl/nao.idl
  std::string idl_text;        // the IDL itself, so a log describes its own types
  uint64_t start_wall_ns = 0;  // CLOCK_REALTIME at start
  uint64_t start_mono_ns = 0;  // robot clock (CLOCK_MONOTONIC) at start
  std::vector<TopicInfo> topics;
};

// Serialized header bytes (magic, version, length, body, CRC32C of the body).
std::vector<uint8_t> encode_header(const FileHeader& h);

struct RecordHeader {
  uint16_t topic = 0;
  uint16_t flags = 0;
  uint32_t length = 0;      // CDR bytes that follow
  uint64_t receive_ns = 0;  // robot clock when the logger received it
  uint64_t source_ns = 0;   // DDS source timestamp (wall clock of the writer), 0 if unknown
};
void put_record_header(uint8_t* dst, const RecordHeader& h);
RecordHeader get_record_header(const uint8_t* src);

struct BlockHeader {
  uint32_t magic = kBlockMagic;
  uint32_t compressed_bytes = 0;
  uint32_t raw_bytes = 0;
  uint32_t records = 0;
  uint64_t first_receive_ns = 0;
  uint64_t last_receive_ns = 0;
  uint32_t crc = 0;  // CRC32C of the first 32 header bytes, then the payload
  uint32_t reserved = 0;
};
void put_block_header(uint8_t* dst, const BlockHeader& h);
BlockHeader get_block_header(const uint8_t* src);

// Per-topic counters the writer logs every second (kStatsTopic): what reached the logger,
// what was dropped because the buffer was full, what was written. Also what the tool shows.
struct TopicCounts {
  uint64_t received = 0;
  uint64_t dropped = 0;
  uint64_t logged = 0;
};
std::vector<uint8_t> encode_stats(uint64_t stamp_ns, const std::vector<TopicCounts>& counts);
// False if the payload is not a stats record.
bool decode_stats(const uint8_t* p, size_t n, uint64_t& stamp_ns, std::vector<TopicCounts>& counts);

}  // namespace naostack::logger
