#include "tools/log/mcap_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <zlib.h>
#include <zstd.h>

namespace naostack::logtool {
namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F
};

template <class T> void put_le(std::vector<uint8_t>& o, T v)
{
  const size_t n = o.size();
  o.resize(n + sizeof v);
  std::memcpy(o.data() + n, &v, sizeof v);
}
void put_str(std::vector<uint8_t>& o, const std::string& s)
{
  put_le<uint32_t>(o, static_cast<uint32_t>(s.size()));
  o.insert(o.end(), s.begin(), s.end());
}
std::vector<uint8_t> record(uint8_t op, const std::vector<uint8_t>& body)
{
  std::vector<uint8_t> r;
  r.reserve(9 + body.size());
  r.push_back(op);
  put_le<uint64_t>(r, body.size());
  r.insert(r.end(), body.begin(), body.end());
  return r;
}

}  // namespace

McapWriter::McapWriter(const std::string& path, Compression c, size_t chunk_bytes)
    : path_(path), compression_(c), chunk_bytes_(chunk_bytes)
{
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  put(std::vector<uint8_t>(kMagic, kMagic + 8));
  std::vector<uint8_t> h;
  put_str(h, "");  // profile: none (CDR with omgidl schemas is self-describing)
  put_str(h, "naostack-log");
  put(record(kHeader, h));
}

McapWriter::~McapWriter()
{
  if (!closed_) {
    try {
      close();
    } catch (...) {
    }
  }
}

void McapWriter::put(const std::vector<uint8_t>& b)
{
  if (std::fwrite(b.data(), 1, b.size(), f_) != b.size()) {
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  }
  offset_ += b.size();
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data)
{
  const uint16_t id = static_cast<uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  std::vector<uint8_t> b;
  put_le<uint16_t>(b, id);
  put_str(b, name);
  put_str(b, encoding);
  put_le<uint32_t>(b, static_cast<uint32_t>(data.size()));
  b.insert(b.end(), data.begin(), data.end());
  schemas_.push_back(record(kSchema, b));
  put(schemas_.back());
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema, const std::string& topic, const std::string& enc,
                                 const std::map<std::string, std::string>& metadata)
{
  const uint16_t id = static_cast<uint16_t>(channels_.size());
  std::vector<uint8_t> b;
  put_le<uint16_t>(b, id);
  put_le<uint16_t>(b, schema);
  put_str(b, topic);
  put_str(b, enc);
  std::vector<uint8_t> m;
  for (const auto& [k, v] : metadata) {
    put_str(m, k);
    put_str(m, v);
  }
  put_le<uint32_t>(b, static_cast<uint32_t>(m.size()));
  b.insert(b.end(), m.begin(), m.end());
  channels_.push_back(record(kChannel, b));
  put(channels_.back());
  return id;
}

void McapWriter::write(uint16_t channel, uint32_t seq, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
                       size_t size)
{
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  chunk_.push_back(kMessage);
  put_le<uint64_t>(chunk_, 2 + 4 + 8 + 8 + size);
  put_le<uint16_t>(chunk_, channel);
  put_le<uint32_t>(chunk_, seq);
  put_le<uint64_t>(chunk_, log_time);
  put_le<uint64_t>(chunk_, publish_time);
  chunk_.insert(chunk_.end(), data, data + size);
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  first_ = std::min(first_, log_time);
  last_ = std::max(last_, log_time);
  channel_counts_[channel]++;
  message_count_++;
  if (chunk_.size() >= chunk_bytes_) flush_chunk();
}

void McapWriter::flush_chunk()
{
  if (chunk_.empty()) return;
  std::vector<uint8_t> payload;
  std::string comp;
  if (compression_ == Compression::zstd) {
    comp = "zstd";
    payload.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(payload.data(), payload.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    payload.resize(n);
  } else {
    payload = chunk_;
  }
  std::vector<uint8_t> b;
  put_le<uint64_t>(b, chunk_start_);
  put_le<uint64_t>(b, chunk_end_);
  put_le<uint64_t>(b, chunk_.size());
  put_le<uint32_t>(b, static_cast<uint32_t>(crc32(0, chunk_.data(), static_cast<uInt>(chunk_.size()))));
  put_str(b, comp);
  put_le<uint64_t>(b, payload.size());
  b.insert(b.end(), payload.begin(), payload.end());
  ChunkIndex ci{};
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = offset_;
  const auto rec = record(kChunk, b);
  ci.length = rec.size();
  ci.compressed = payload.size();
  ci.uncompressed = chunk_.size();
  put(rec);
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<uint8_t> m;
    put_le<uint16_t>(m, channel);
    put_le<uint32_t>(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      put_le<uint64_t>(m, t);
      put_le<uint64_t>(m, off);
    }
    ci.index_offsets[channel] = offset_;
    put(record(kMessageIndex, m));
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(ci);
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
}

void McapWriter::close()
{
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  std::vector<uint8_t> de;
  put_le<uint32_t>(de, 0);  // data section CRC not computed (allowed: 0)
  put(record(kDataEnd, de));
  const uint64_t summary_start = offset_;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t op, const std::vector<std::vector<uint8_t>>& recs) {
    if (recs.empty()) return;
    const uint64_t s = offset_;
    for (const auto& r : recs) put(r);
    groups.emplace_back(op, s, offset_ - s);
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::vector<uint8_t> st;
  put_le<uint64_t>(st, message_count_);
  put_le<uint16_t>(st, static_cast<uint16_t>(schemas_.size()));
  put_le<uint32_t>(st, static_cast<uint32_t>(channels_.size()));
  put_le<uint32_t>(st, 0);
  put_le<uint32_t>(st, 0);
  put_le<uint32_t>(st, static_cast<uint32_t>(chunk_indexes_.size()));
  put_le<uint64_t>(st, message_count_ ? first_ : 0);
  put_le<uint64_t>(st, message_count_ ? last_ : 0);
  put_le<uint32_t>(st, static_cast<uint32_t>(channel_counts_.size() * 10));
  for (const auto& [c, n] : channel_counts_) {
    put_le<uint16_t>(st, c);
    put_le<uint64_t>(st, n);
  }
  group(kStatistics, {record(kStatistics, st)});
  std::vector<std::vector<uint8_t>> cis;
  for (const auto& ci : chunk_indexes_) {
    std::vector<uint8_t> b;
    put_le<uint64_t>(b, ci.start);
    put_le<uint64_t>(b, ci.end);
    put_le<uint64_t>(b, ci.offset);
    put_le<uint64_t>(b, ci.length);
    put_le<uint32_t>(b, static_cast<uint32_t>(ci.index_offsets.size() * 10));
    for (const auto& [c, o] : ci.index_offsets) {
      put_le<uint16_t>(b, c);
      put_le<uint64_t>(b, o);
    }
    put_le<uint64_t>(b, ci.index_length);
    put_str(b, compression_ == Compression::zstd ? "zstd" : "");
    put_le<uint64_t>(b, ci.compressed);
    put_le<uint64_t>(b, ci.uncompressed);
    cis.push_back(record(kChunkIndex, b));
  }
  group(kChunkIndex, cis);
  const uint64_t summary_offset_start = offset_;
  for (const auto& [op, s, len] : groups) {
    std::vector<uint8_t> b;
    b.push_back(op);
    put_le<uint64_t>(b, s);
    put_le<uint64_t>(b, len);
    put(record(kSummaryOffset, b));
  }
  std::vector<uint8_t> ft;
  put_le<uint64_t>(ft, summary_start);
  put_le<uint64_t>(ft, summary_offset_start);
  put_le<uint32_t>(ft, 0);  // summary CRC not computed (allowed: 0)
  put(record(kFooter, ft));
  put(std::vector<uint8_t>(kMagic, kMagic + 8));
  if (std::fclose(f_) != 0) {
    f_ = nullptr;
    throw std::runtime_error(path_ + ": close failed: " + std::strerror(errno));
  }
  f_ = nullptr;
}

}  // namespace naostack::logtool
