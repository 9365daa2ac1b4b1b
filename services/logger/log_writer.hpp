// Writes a log file: the header, then blocks of whole records, each Snappy-compressed (§4.1:
// "compressing the data and writing it to disk afterwards takes less time than to directly
// store the uncompressed data") and written with a single write(), so a crash leaves a file
// that reads up to its last complete block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "services/logger/log_format.hpp"

namespace naostack::logger {

class LogFileWriter {
public:
  // Preallocates the block buffers: blocks of up to raw_block_bytes (a single record larger
  // than that gets a block of its own, up to max_record_bytes).
  LogFileWriter(size_t raw_block_bytes, size_t max_record_bytes);
  ~LogFileWriter();
  LogFileWriter(const LogFileWriter&) = delete;
  LogFileWriter& operator=(const LogFileWriter&) = delete;

  // Creates (truncates) path and writes the header. False with error() on failure.
  bool open(const std::string& path, const FileHeader& header);
  // Appends one record to the current block, flushing the block first when it is full.
  bool add(const RecordHeader& h, const uint8_t* cdr);
  // As add(), when the caller has the record (24-byte header + CDR) as one span already.
  bool add_raw(const uint8_t* record, size_t bytes);
  // Compresses and writes the current block (nothing if empty).
  bool flush();
  // fdatasync(): what was written survives a power loss.
  bool sync();
  void close();

  bool ok() const { return error_.empty(); }
  // The last failure was a full disk (ENOSPC, EDQUOT) while writing a block or syncing: the
  // file was cut back to its last whole block and the block is kept, so retry() can write it
  // once there is space again, losing nothing. Any other failure is final.
  bool retryable() const { return pending_ != Pending::none; }
  // Tries the failed block (or sync) again: true, and ok() again, once it is written.
  bool retry();
  const std::string& error() const { return error_; }
  const std::string& path() const { return path_; }
  bool is_open() const { return fd_ >= 0; }
  size_t pending_bytes() const { return raw_used_; }
  uint64_t pending_since_ns() const { return first_ns_; }
  uint64_t bytes_written() const { return bytes_written_; }  // file bytes, header included
  uint64_t raw_bytes() const { return raw_total_; }          // uncompressed record bytes flushed
  uint64_t records_written() const { return records_total_; }
  uint64_t blocks_written() const { return blocks_; }

  // A slow disk on purpose (tests, benchmarks): at most bytes_per_s, in chunks of chunk bytes;
  // 0 = unthrottled.
  void set_throttle(double bytes_per_s, size_t chunk = 64 * 1024);

private:
  bool write_all(const uint8_t* p, size_t n);
  bool fail(const std::string& what, int err);
  bool write_block();
  enum class Pending { none, block, sync };
  Pending pending_ = Pending::none;
  int last_errno_ = 0;

  int fd_ = -1;
  std::string path_;
  std::string error_;
  size_t block_cap_;
  size_t raw_limit_;
  std::unique_ptr<uint8_t[]> raw_;
  std::unique_ptr<uint8_t[]> out_;
  size_t out_cap_ = 0;
  size_t out_used_ = 0;  // the compressed block in out_ (kept for retry())
  size_t raw_used_ = 0;
  uint32_t raw_records_ = 0;
  uint64_t first_ns_ = 0, last_ns_ = 0;
  uint64_t bytes_written_ = 0, raw_total_ = 0, records_total_ = 0, blocks_ = 0;
  double throttle_bps_ = 0;
  size_t throttle_chunk_ = 64 * 1024;
  uint64_t throttle_start_ns_ = 0;
  uint64_t throttle_bytes_ = 0;
};

}  // namespace naostack::logger
