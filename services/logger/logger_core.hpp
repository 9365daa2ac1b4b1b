// The logger without DDS (paper §4.1): receiving threads put records into the in-memory ring
// without blocking or allocating; one writer thread at idle priority takes the oldest records,
// compresses them in Snappy blocks and writes them. A full ring drops the new record and counts
// it per topic; a failing disk stops logging with a message, and the caller keeps running.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "services/logger/log_format.hpp"
#include "services/logger/log_writer.hpp"
#include "services/logger/ring_buffer.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::logger {

// In the units of config/logger.yaml; keys, limits and meaning: options_table().
struct LoggerOptions {
  std::string file;         // log file path (not a parameter: the node makes it from directory and file)
  double buffer_mb;         // in-memory ring, MiB
  double block_kb;          // uncompressed bytes per Snappy block, KiB
  double max_record_kb;     // larger samples are dropped (and counted), KiB
  double flush_interval_s;  // a partly filled block is written after this long
  double sync_interval_s;   // fdatasync period (power-loss safety); 0 = never
  double stats_interval_s;  // per-topic counters into the log; 0 = never
  double throttle_mbps;     // deliberately slow writer (tests, benchmarks), MB/s; 0 = off
  bool idle_priority;       // SCHED_IDLE, else nice 19

  size_t buffer_bytes() const { return static_cast<size_t>(buffer_mb * 1024 * 1024); }
  size_t block_bytes() const { return static_cast<size_t>(block_kb * 1024); }
  size_t max_record_bytes() const { return static_cast<size_t>(max_record_kb * 1024); }
  double throttle_bytes_per_s() const { return throttle_mbps * 1e6; }
};
const runtime::ParamTable<LoggerOptions>& options_table();

struct LoggerStats {
  bool logging = false;  // file open, no error, enabled
  bool enabled = false;
  size_t buffer_bytes = 0;
  size_t buffer_used = 0;
  uint64_t bytes_received = 0;     // record bytes accepted into the ring
  uint64_t bytes_written = 0;      // file bytes
  uint64_t raw_bytes_written = 0;  // record bytes those blocks hold
  uint64_t records_written = 0;
  uint64_t dropped = 0;          // all topics
  double compression_ratio = 0;  // raw / compressed
  std::string file;
  std::string error;
  std::string priority;  // what the writer thread got: "SCHED_IDLE" or "nice 19" or ...
  std::vector<TopicCounts> topics;
};

class LoggerCore {
public:
  // Topics are header.topics (record topic id = index). Maps the buffer; throws on failure.
  LoggerCore(const LoggerOptions& options, FileHeader header);
  ~LoggerCore();
  LoggerCore(const LoggerCore&) = delete;
  LoggerCore& operator=(const LoggerCore&) = delete;

  // Opens the file and starts the writer thread. False (and stats().error) if the file cannot
  // be created; the caller keeps running without logging.
  bool start();
  // Writes everything buffered, closes the file, joins the writer. Idempotent.
  void stop();

  // Real-time side, any thread: a record of cdr_bytes for topic, filled in place.
  struct Pending {
    RecordRing::Slot slot;
    uint16_t topic = 0;
    uint8_t* cdr = nullptr;  // cdr_bytes writable bytes
  };
  // False if not logging (nothing counted) or the ring is full (counted as a drop of topic).
  bool begin(uint16_t topic, uint32_t cdr_bytes, uint16_t flags, uint64_t receive_ns, Pending& p);
  void finish(Pending& p, uint64_t source_ns);
  // The sample turned out invalid: not logged, not counted.
  void abandon(Pending& p);
  // begin + copy + finish.
  bool log(uint16_t topic, const void* cdr, uint32_t cdr_bytes, uint16_t flags, uint64_t receive_ns,
           uint64_t source_ns);
  // A text event into the log (logging paused/resumed, why); not for the real-time side.
  void log_event(const std::string& text, uint64_t receive_ns);
  // Renames the open log file (the writer keeps writing to it); false and `error` naming both
  // paths when the rename failed (the file keeps its name). The logger node names its files after
  // the robot's identity, which can change while it logs (issue 18).
  bool rename_file(const std::string& to, std::string& error);

  // Game state gating (§4: log while playing); samples while disabled are neither logged nor
  // counted as drops.
  void set_enabled(bool on) { enabled_.store(on, std::memory_order_relaxed); }
  bool enabled() const { return enabled_.load(std::memory_order_relaxed); }
  bool accepting() const { return accepting_.load(std::memory_order_relaxed) && enabled(); }

  LoggerStats stats() const;
  size_t topic_count() const { return ntopics_; }
  const FileHeader& header() const { return header_; }

private:
  void writer_loop();
  // After the writer thread is gone: what is left in the ring, the last stats, flush, sync.
  void finish_writing();
  void publish_counts();
  void write_stats(uint64_t now);
  void fail(const std::string& error);
  struct Counters {
    std::atomic<uint64_t> received{0};
    std::atomic<uint64_t> dropped{0};
    std::atomic<uint64_t> logged{0};
  };

  LoggerOptions opt_;
  size_t max_record_bytes_;
  FileHeader header_;
  size_t ntopics_;
  std::unique_ptr<Counters[]> counters_;  // ntopics_ + 1 (the last: the logger's own records)
  RecordRing ring_;
  LogFileWriter writer_;
  std::thread thread_;
  bool write_failed_ = false;       // the writer thread's, then stop()'s once it is joined
  bool waiting_for_space_ = false;  // the same: a full disk, a block kept for retry
  static constexpr double kDiskFullRetryS = 0.5;
  std::atomic<bool> stop_{false};
  std::atomic<bool> accepting_{false};
  std::atomic<bool> enabled_{true};
  std::atomic<uint64_t> bytes_received_{0};
  std::atomic<uint64_t> bytes_written_{0}, raw_written_{0}, records_written_{0};
  mutable std::mutex mu_;  // error_, priority_
  std::string error_;
  std::string transient_error_;  // a full disk while it lasts (writing resumes after it)
  std::string priority_;
  bool started_ = false;
};

}  // namespace naostack::logger
