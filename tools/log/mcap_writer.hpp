// A small MCAP writer (https://mcap.dev/spec): chunked, zstd or uncompressed, with message
// indexes and a summary section (schemas, channels, statistics, chunk indexes), so Foxglove
// opens and seeks the file. Messages are CDR with the IDL as an "omgidl" schema.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace naostack::logtool {

class McapWriter {
public:
  enum class Compression { none, zstd };
  // Throws std::runtime_error if the file cannot be created.
  McapWriter(const std::string& path, Compression compression, size_t chunk_bytes = 1 << 20);
  ~McapWriter();
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  void write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
             size_t size);
  // Writes the last chunk, the summary and the footer. Throws on I/O errors.
  void close();
  uint64_t messages() const { return message_count_; }
  uint64_t chunks() const { return chunk_indexes_.size(); }

private:
  struct ChunkIndex {
    uint64_t start, end, offset, length, index_length, compressed, uncompressed;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  void flush_chunk();
  void put(const std::vector<uint8_t>& bytes);

  std::FILE* f_ = nullptr;
  std::string path_;
  Compression compression_;
  size_t chunk_bytes_;
  uint64_t offset_ = 0;
  std::vector<std::vector<uint8_t>> schemas_, channels_;                        // serialized records
  std::vector<uint8_t> chunk_;                                                  // uncompressed chunk records
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (time, offset)
  uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_ = UINT64_MAX, last_ = 0;
  bool closed_ = false;
};

}  // namespace naostack::logtool
