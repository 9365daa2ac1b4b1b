#include "services/logger/logger_core.hpp"

#include "services/common/realtime/realtime.hpp"
#include "services/runtime/clock.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <ctime>

namespace naostack::logger {
namespace {

// §4.1: "a new non-real time process ... data is only written when there is some spare time".
std::string lower_priority(bool idle)
{
  return idle ? realtime::lower_to_idle() : "normal";
}

}  // namespace

const runtime::ParamTable<LoggerOptions>& options_table()
{
  using runtime::at_least;
  static const auto t =
      runtime::ParamTable<LoggerOptions>()
          .number("buffer_mb", &LoggerOptions::buffer_mb, at_least(1.0 / 16), "MiB",
                  "in-memory buffer (§4.1: \"a large buffer (600MB)\"); at least 64 KiB")
          .number("block_kb", &LoggerOptions::block_kb, at_least(1), "KiB",
                  "uncompressed record bytes per Snappy block (§4.1 compresses before writing)")
          .number("max_record_kb", &LoggerOptions::max_record_kb, at_least(0), "KiB",
                  "larger samples are dropped and counted (a full image is 600 KiB)")
          .number("flush_interval_s", &LoggerOptions::flush_interval_s, at_least(0), "s",
                  "a partly filled block is written after this long: at most this much lost on a crash")
          .number("sync_interval_s", &LoggerOptions::sync_interval_s, at_least(0), "s",
                  "fdatasync period, for power loss (SIGKILL loses nothing written); 0: never")
          .number("stats_interval_s", &LoggerOptions::stats_interval_s, at_least(0), "s",
                  "per-topic received/dropped/logged counters into the log; 0: never")
          .number("throttle_mbps", &LoggerOptions::throttle_mbps, at_least(0), "MB/s",
                  "deliberately slow writer (tests, benchmarks); 0: as fast as the disk")
          .flag("idle_priority", &LoggerOptions::idle_priority,
                "§4.1 writer \"non-real time\": SCHED_IDLE, else nice 19");
  return t;
}

LoggerCore::LoggerCore(const LoggerOptions& options, FileHeader header)
    : opt_(options), max_record_bytes_(options.max_record_bytes()), header_(std::move(header)),
      ntopics_(header_.topics.size()), counters_(new Counters[header_.topics.size() + 1]),
      ring_(options.buffer_bytes()), writer_(options.block_bytes(), max_record_bytes_ + kRecordHeaderBytes)
{
  if (ntopics_ >= kEventTopic) throw std::runtime_error("logger: too many topics");
  writer_.set_throttle(opt_.throttle_bytes_per_s());
}

LoggerCore::~LoggerCore()
{
  stop();
}

bool LoggerCore::start()
{
  if (started_) return accepting_.load();
  started_ = true;
  if (!writer_.open(opt_.file, header_)) {
    fail(writer_.error());
    return false;
  }
  accepting_.store(true);
  thread_ = std::thread([this] { writer_loop(); });
  return true;
}

void LoggerCore::stop()
{
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
    // The rest is written here, at the priority of whoever stops the logger: the writer runs at
    // idle priority (§4.1), and on a busy machine a drain left to it took longer than the
    // launcher's stop timeout (issue 20), so the SIGKILL lost what was buffered.
    finish_writing();
  }
  accepting_.store(false);
  writer_.close();
}

void LoggerCore::publish_counts()
{
  bytes_written_.store(writer_.bytes_written());
  raw_written_.store(writer_.raw_bytes());
  records_written_.store(writer_.records_written());
}

void LoggerCore::finish_writing()
{
  // Stopped while the disk was full: one more try, then what cannot be written is lost (and
  // the error says so).
  if (waiting_for_space_ && !writer_.retry()) {
    write_failed_ = true;
    fail(writer_.error());
  }
  waiting_for_space_ = false;
  uint32_t n = 0;
  while (const uint8_t* rec = ring_.peek(n)) {
    if (!write_failed_ && !writer_.add_raw(rec, n)) {
      write_failed_ = true;
      fail(writer_.error());
    }
    ring_.pop();
  }
  if (!write_failed_) {
    write_stats(runtime::now_ns());
    if (!writer_.flush() || !writer_.sync()) fail(writer_.error());
  }
  publish_counts();
  accepting_.store(false);
  writer_.close();
}

void LoggerCore::fail(const std::string& error)
{
  accepting_.store(false);
  std::lock_guard lock(mu_);
  if (error_.empty()) error_ = error;
}

bool LoggerCore::begin(uint16_t topic, uint32_t cdr_bytes, uint16_t flags, uint64_t receive_ns, Pending& p)
{
  if (!accepting_.load(std::memory_order_relaxed) || !enabled_.load(std::memory_order_relaxed)) return false;
  Counters& c = counters_[topic < ntopics_ ? topic : ntopics_];
  c.received.fetch_add(1, std::memory_order_relaxed);
  if (cdr_bytes > max_record_bytes_ || !ring_.reserve(kRecordHeaderBytes + cdr_bytes, p.slot)) {
    c.dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  RecordHeader h;
  h.topic = topic;
  h.flags = flags;
  h.length = cdr_bytes;
  h.receive_ns = receive_ns;
  put_record_header(p.slot.data, h);
  p.topic = topic;
  p.cdr = p.slot.data + kRecordHeaderBytes;
  return true;
}

void LoggerCore::finish(Pending& p, uint64_t source_ns)
{
  std::memcpy(p.slot.data + 16, &source_ns, 8);
  ring_.commit(p.slot);
  counters_[p.topic < ntopics_ ? p.topic : ntopics_].logged.fetch_add(1, std::memory_order_relaxed);
  bytes_received_.fetch_add(p.slot.payload_bytes, std::memory_order_relaxed);
  p.cdr = nullptr;
}

void LoggerCore::abandon(Pending& p)
{
  ring_.cancel(p.slot);
  counters_[p.topic < ntopics_ ? p.topic : ntopics_].received.fetch_sub(1, std::memory_order_relaxed);
  p.cdr = nullptr;
}

bool LoggerCore::log(uint16_t topic, const void* cdr, uint32_t n, uint16_t flags, uint64_t receive_ns,
                     uint64_t source_ns)
{
  Pending p;
  if (!begin(topic, n, flags, receive_ns, p)) return false;
  if (n) std::memcpy(p.cdr, cdr, n);
  finish(p, source_ns);
  return true;
}

bool LoggerCore::rename_file(const std::string& to, std::string& error)
{
  std::lock_guard lock(mu_);
  if (to == opt_.file) return true;
  std::error_code ec;
  std::filesystem::rename(opt_.file, to, ec);
  if (ec) {
    error = "cannot rename " + opt_.file + " to " + to + ": " + ec.message();
    return false;
  }
  opt_.file = to;
  return true;
}

void LoggerCore::log_event(const std::string& text, uint64_t receive_ns)
{
  if (!accepting_.load()) return;
  Pending p;
  if (!ring_.reserve(kRecordHeaderBytes + static_cast<uint32_t>(text.size()), p.slot)) {
    counters_[ntopics_].dropped++;
    return;
  }
  RecordHeader h;
  h.topic = kEventTopic;
  h.length = static_cast<uint32_t>(text.size());
  h.receive_ns = receive_ns;
  put_record_header(p.slot.data, h);
  std::memcpy(p.slot.data + kRecordHeaderBytes, text.data(), text.size());
  ring_.commit(p.slot);
}

void LoggerCore::write_stats(uint64_t now)
{
  std::vector<TopicCounts> counts(ntopics_);
  for (size_t i = 0; i < ntopics_; ++i) {
    counts[i].received = counters_[i].received.load();
    counts[i].dropped = counters_[i].dropped.load();
    counts[i].logged = counters_[i].logged.load();
  }
  const auto payload = encode_stats(now, counts);
  RecordHeader h;
  h.topic = kStatsTopic;
  h.length = static_cast<uint32_t>(payload.size());
  h.receive_ns = now;
  writer_.add(h, payload.data());
}

void LoggerCore::writer_loop()
{
  {
    const auto prio = lower_priority(opt_.idle_priority);
    std::lock_guard lock(mu_);
    priority_ = prio;
  }
  const auto to_ns = [](double s) { return static_cast<uint64_t>(s * 1e9); };
  uint64_t last_stats = runtime::now_ns();
  uint64_t last_sync = last_stats;
  uint64_t block_opened = 0;
  uint64_t last_retry = 0;
  bool& failed = write_failed_;
  // A full disk is no failure: the records wait in the ring (§4.1's buffer is there to ride out
  // a slow or full disk), the error is reported while it lasts, and writing goes on from the
  // kept block once there is space. Only when the ring is full are records dropped (counted).
  bool& waiting = waiting_for_space_;
  auto write_failure = [&] {
    if (writer_.retryable()) {
      waiting = true;
      std::lock_guard lock(mu_);
      transient_error_ = writer_.error() + "; retrying, records are kept in the buffer";
    } else {
      waiting = false;
      failed = true;
      fail(writer_.error());
    }
  };
  for (;;) {
    if (stop_.load()) break;  // stop() writes the rest
    if (waiting) {
      const uint64_t now = runtime::now_ns();
      if (now - last_retry < to_ns(kDiskFullRetryS)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      last_retry = now;
      if (!writer_.retry()) {
        write_failure();
        continue;
      }
      waiting = false;
      publish_counts();
      std::lock_guard lock(mu_);
      transient_error_.clear();
    }
    uint32_t n = 0;
    int burst = 0;
    while (const uint8_t* rec = ring_.peek(n)) {
      if (!failed) {
        const size_t before = writer_.blocks_written();
        if (!writer_.add_raw(rec, n)) {
          write_failure();
          if (waiting) break;  // the record stays in the ring
        } else if (writer_.blocks_written() != before) {
          block_opened = 0;
          publish_counts();
        }
        if (!block_opened && writer_.pending_bytes()) block_opened = runtime::now_ns();
      }
      ring_.pop();                // after a failure the ring is drained and discarded
      if (++burst == 256) break;  // look at the clocks now and then
    }
    const uint64_t now = runtime::now_ns();
    if (!failed && !waiting) {
      if (opt_.stats_interval_s > 0 && now - last_stats >= to_ns(opt_.stats_interval_s)) {
        last_stats = now;
        write_stats(now);
        if (!block_opened) block_opened = now;
      }
      if (writer_.pending_bytes() && now - block_opened >= to_ns(opt_.flush_interval_s)) {
        if (!writer_.flush()) write_failure();
        block_opened = 0;
        publish_counts();
      }
      if (!failed && opt_.sync_interval_s > 0 && now - last_sync >= to_ns(opt_.sync_interval_s)) {
        last_sync = now;
        if (!writer_.sync()) write_failure();
      }
    }
    if (burst < 256) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

LoggerStats LoggerCore::stats() const
{
  LoggerStats s;
  s.enabled = enabled();
  s.buffer_bytes = ring_.capacity();
  s.buffer_used = ring_.used();
  s.bytes_received = bytes_received_.load();
  s.bytes_written = bytes_written_.load();
  s.raw_bytes_written = raw_written_.load();
  s.records_written = records_written_.load();
  const uint64_t data_bytes = s.bytes_written;
  s.compression_ratio = data_bytes ? static_cast<double>(s.raw_bytes_written) / static_cast<double>(data_bytes) : 0.0;
  {
    std::lock_guard lock(mu_);
    s.file = opt_.file;
    s.error = error_.empty() ? transient_error_ : error_;
    s.priority = priority_;
  }
  s.logging = accepting_.load() && s.enabled && s.error.empty();
  s.topics.resize(ntopics_);
  for (size_t i = 0; i <= ntopics_; ++i) {
    const uint64_t d = counters_[i].dropped.load();
    s.dropped += d;
    if (i < ntopics_) s.topics[i] = {counters_[i].received.load(), d, counters_[i].logged.load()};
  }
  return s;
}

}  // namespace naostack::logger
