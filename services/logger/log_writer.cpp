#include "services/logger/log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <thread>

#include <snappy.h>

#include "services/logger/crc32c.hpp"
#include "services/runtime/clock.hpp"

namespace naostack::logger {
namespace {

const char* errno_name(int e)
{
  switch (e) {
    case ENOSPC:
      return "ENOSPC";
    case EDQUOT:
      return "EDQUOT";
    case EIO:
      return "EIO";
    case EFBIG:
      return "EFBIG";
    case EROFS:
      return "EROFS";
    case EACCES:
      return "EACCES";
    case ENOENT:
      return "ENOENT";
    case EBADF:
      return "EBADF";
    default:
      return "errno";
  }
}

}  // namespace

LogFileWriter::LogFileWriter(size_t raw_block_bytes, size_t max_record_bytes)
    : block_cap_(raw_block_bytes > max_record_bytes ? raw_block_bytes : max_record_bytes), raw_limit_(raw_block_bytes)
{
  raw_.reset(new uint8_t[block_cap_]);
  out_cap_ = kBlockHeaderBytes + snappy::MaxCompressedLength(block_cap_);
  out_.reset(new uint8_t[out_cap_]);
}

LogFileWriter::~LogFileWriter()
{
  close();
}

bool LogFileWriter::fail(const std::string& what, int err)
{
  last_errno_ = err;
  error_ = what + " " + path_ + " failed at byte " + std::to_string(bytes_written_) + ": " + std::strerror(err) + " (" +
           errno_name(err) + ")";
  return false;
}

void LogFileWriter::set_throttle(double bytes_per_s, size_t chunk)
{
  throttle_bps_ = bytes_per_s;
  throttle_chunk_ = chunk ? chunk : 64 * 1024;
  throttle_start_ns_ = 0;
  throttle_bytes_ = 0;
}

bool LogFileWriter::open(const std::string& path, const FileHeader& header)
{
  close();
  path_ = path;
  error_.clear();
  pending_ = Pending::none;
  bytes_written_ = raw_total_ = records_total_ = blocks_ = 0;
  raw_used_ = 0;
  raw_records_ = 0;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return fail("open", errno);
  const auto h = encode_header(header);
  return write_all(h.data(), h.size());
}

bool LogFileWriter::write_all(const uint8_t* p, size_t n)
{
  if (fd_ < 0) {
    if (error_.empty()) error_ = "log file is not open";
    return false;
  }
  while (n > 0) {
    size_t step = n;
    if (throttle_bps_ > 0) {
      // Deliberately slow disk: never more than throttle_bps_ on average since the first write.
      step = n < throttle_chunk_ ? n : throttle_chunk_;
      const uint64_t now = runtime::now_ns();
      if (!throttle_start_ns_) throttle_start_ns_ = now;
      const uint64_t due = throttle_start_ns_ + static_cast<uint64_t>(throttle_bytes_ / throttle_bps_ * 1e9);
      if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    }
    const ssize_t w = ::write(fd_, p, step);
    if (w < 0) {
      if (errno == EINTR) continue;
      return fail("write to", errno);
    }
    if (w == 0) return fail("write to", EIO);
    p += w;
    n -= static_cast<size_t>(w);
    bytes_written_ += static_cast<uint64_t>(w);
    throttle_bytes_ += static_cast<uint64_t>(w);
  }
  return true;
}

bool LogFileWriter::add(const RecordHeader& h, const uint8_t* cdr)
{
  const size_t need = kRecordHeaderBytes + h.length;
  if (need > block_cap_) {
    error_ = "record of " + std::to_string(need) + " bytes larger than the largest block (" +
             std::to_string(block_cap_) + ")";
    return false;
  }
  if (raw_used_ && raw_used_ + need > raw_limit_ && !flush()) return false;  // the record is not taken
  if (!ok()) return false;
  put_record_header(raw_.get() + raw_used_, h);
  if (h.length) std::memcpy(raw_.get() + raw_used_ + kRecordHeaderBytes, cdr, h.length);
  if (!raw_records_) first_ns_ = h.receive_ns;
  last_ns_ = h.receive_ns;
  raw_used_ += need;
  raw_records_++;
  return true;
}

bool LogFileWriter::add_raw(const uint8_t* record, size_t bytes)
{
  if (bytes < kRecordHeaderBytes) {
    error_ = "record shorter than its header";
    return false;
  }
  const RecordHeader h = get_record_header(record);
  if (kRecordHeaderBytes + h.length != bytes) {
    error_ = "record length " + std::to_string(h.length) + " does not match its span of " + std::to_string(bytes);
    return false;
  }
  return add(h, record + kRecordHeaderBytes);
}

bool LogFileWriter::flush()
{
  if (!raw_used_) return ok();
  if (!ok()) return false;
  size_t compressed = 0;
  snappy::RawCompress(reinterpret_cast<const char*>(raw_.get()), raw_used_,
                      reinterpret_cast<char*>(out_.get() + kBlockHeaderBytes), &compressed);
  BlockHeader bh;
  bh.compressed_bytes = static_cast<uint32_t>(compressed);
  bh.raw_bytes = static_cast<uint32_t>(raw_used_);
  bh.records = raw_records_;
  bh.first_receive_ns = first_ns_;
  bh.last_receive_ns = last_ns_;
  put_block_header(out_.get(), bh);
  uint32_t crc = crc32c(out_.get(), 32);
  crc = crc32c(out_.get() + kBlockHeaderBytes, compressed, crc);
  bh.crc = crc;
  put_block_header(out_.get(), bh);
  out_used_ = kBlockHeaderBytes + compressed;
  return write_block();
}

bool LogFileWriter::write_block()
{
  const uint64_t start = bytes_written_;
  if (!write_all(out_.get(), out_used_)) {
    if (last_errno_ == ENOSPC || last_errno_ == EDQUOT) {
      // The disk is full: cut what part of the block went out (the file ends on a whole block
      // again) and keep the block for retry().
      if (::ftruncate(fd_, static_cast<off_t>(start)) == 0 && ::lseek(fd_, static_cast<off_t>(start), SEEK_SET) >= 0) {
        bytes_written_ = start;
        pending_ = Pending::block;
      } else {
        fail("cutting back the partial block of", errno);
      }
    }
    return false;
  }
  raw_total_ += raw_used_;
  records_total_ += raw_records_;
  blocks_++;
  raw_used_ = 0;
  raw_records_ = 0;
  return true;
}

bool LogFileWriter::sync()
{
  if (fd_ < 0) return false;
  if (::fdatasync(fd_) != 0 && errno != EINVAL) {
    fail("fdatasync of", errno);
    if (last_errno_ == ENOSPC || last_errno_ == EDQUOT) pending_ = Pending::sync;
    return false;
  }
  return true;
}

bool LogFileWriter::retry()
{
  if (pending_ == Pending::none) return ok();
  const Pending what = pending_;
  pending_ = Pending::none;
  error_.clear();
  return what == Pending::block ? write_block() : sync();
}

void LogFileWriter::close()
{
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace naostack::logger
