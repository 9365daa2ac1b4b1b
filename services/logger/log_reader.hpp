// Reads a log file block by block. A file cut anywhere reads up to its last complete block and
// says how many bytes were cut; a corrupt block (bad CRC, bad lengths, bad Snappy data, records
// that do not add up) is skipped with a message naming its offset, and reading resumes at the
// next block that checks out. Never trusts a length it has not bounded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "services/logger/log_format.hpp"

namespace naostack::logger {

// The file cannot be read at all (missing, not a log, header corrupt).
class LogError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Where bytes come from: a file (pread) or memory (tests, the fuzzer).
class ByteSource {
public:
  virtual ~ByteSource() = default;
  virtual uint64_t size() const = 0;
  // Reads n bytes at off; false if fewer are there.
  virtual bool read(uint64_t off, size_t n, uint8_t* dst) const = 0;
};
std::unique_ptr<ByteSource> open_file_source(const std::string& path);        // throws LogError
std::unique_ptr<ByteSource> memory_source(const uint8_t* data, size_t size);  // does not copy

struct Record {
  RecordHeader header;
  const uint8_t* cdr = nullptr;  // header.length bytes, valid until the next block is read
};

struct ReadIssue {
  uint64_t offset;
  std::string message;
};

class LogReader {
public:
  explicit LogReader(const std::string& path);
  explicit LogReader(std::unique_ptr<ByteSource> source);

  const FileHeader& header() const { return header_; }
  // Loads the next good block; false at the end of the file.
  bool next_block();
  const BlockHeader& block() const { return block_; }
  uint64_t block_offset() const { return block_offset_; }
  const std::vector<Record>& records() const { return records_; }
  // Calls fn for every record of every remaining block.
  void for_each(const std::function<void(const Record&)>& fn);

  // What went wrong so far: skipped blocks, the cut at the end.
  const std::vector<ReadIssue>& issues() const { return issues_; }
  bool truncated() const { return truncated_bytes_ > 0; }
  uint64_t truncated_bytes() const { return truncated_bytes_; }  // bytes after the last good block
  uint64_t skipped_blocks() const { return skipped_blocks_; }
  uint64_t good_blocks() const { return good_blocks_; }
  uint64_t file_size() const { return src_->size(); }
  // Topic name of a record (logger's own records included).
  std::string topic_name(uint16_t id) const;

private:
  void read_header();
  // Checks the block at off; on success fills the block state and returns true.
  bool try_block(uint64_t off, std::string& why);

  std::unique_ptr<ByteSource> src_;
  FileHeader header_;
  uint64_t pos_ = 0;
  BlockHeader block_;
  uint64_t block_offset_ = 0;
  std::vector<uint8_t> compressed_;
  std::vector<uint8_t> raw_;
  std::vector<Record> records_;
  std::vector<ReadIssue> issues_;
  uint64_t truncated_bytes_ = 0;
  uint64_t skipped_blocks_ = 0;
  uint64_t good_blocks_ = 0;
  bool done_ = false;
};

}  // namespace naostack::logger
