#include "services/logger/log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <snappy.h>

#include "services/logger/crc32c.hpp"

namespace naostack::logger {
namespace {

class FileSource : public ByteSource {
public:
  explicit FileSource(const std::string& path) : path_(path)
  {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw LogError(path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (fstat(fd_, &st) != 0) {
      ::close(fd_);
      throw LogError(path + ": cannot stat: " + std::strerror(errno));
    }
    size_ = static_cast<uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  uint64_t size() const override { return size_; }
  bool read(uint64_t off, size_t n, uint8_t* dst) const override
  {
    if (off > size_ || n > size_ - off) return false;
    size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, dst + done, n - done, static_cast<off_t>(off + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      done += static_cast<size_t>(r);
    }
    return true;
  }

private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

class MemorySource : public ByteSource {
public:
  MemorySource(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  uint64_t size() const override { return n_; }
  bool read(uint64_t off, size_t n, uint8_t* dst) const override
  {
    if (off > n_ || n > n_ - off) return false;
    if (n) std::memcpy(dst, d_ + off, n);
    return true;
  }

private:
  const uint8_t* d_;
  size_t n_;
};

// Cursor over the header body; every read is bounds-checked.
struct Cursor {
  const uint8_t* p;
  size_t n;
  size_t i = 0;
  template <class T> T get(const char* what)
  {
    if (n - i < sizeof(T)) throw LogError(std::string("log header: cut in ") + what);
    T v;
    std::memcpy(&v, p + i, sizeof v);
    i += sizeof v;
    return v;
  }
  std::string str(const char* what)
  {
    const uint32_t len = get<uint32_t>(what);
    if (n - i < len)
      throw LogError(std::string("log header: ") + what + " of " + std::to_string(len) + " bytes runs past the header");
    std::string s(reinterpret_cast<const char*>(p + i), len);
    i += len;
    return s;
  }
};

std::string hex(uint32_t v)
{
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

}  // namespace

std::unique_ptr<ByteSource> open_file_source(const std::string& path)
{
  return std::make_unique<FileSource>(path);
}
std::unique_ptr<ByteSource> memory_source(const uint8_t* data, size_t size)
{
  return std::make_unique<MemorySource>(data, size);
}

LogReader::LogReader(const std::string& path) : src_(open_file_source(path))
{
  read_header();
}
LogReader::LogReader(std::unique_ptr<ByteSource> source) : src_(std::move(source))
{
  read_header();
}

void LogReader::read_header()
{
  uint8_t fixed[16];
  if (!src_->read(0, 16, fixed)) throw LogError("not a naostack log: shorter than its 16-byte header");
  if (std::memcmp(fixed, kFileMagic, 8) != 0) throw LogError("not a naostack log: bad magic");
  uint32_t version, len;
  std::memcpy(&version, fixed + 8, 4);
  std::memcpy(&len, fixed + 12, 4);
  if (version != kFormatVersion) {
    throw LogError("log format version " + std::to_string(version) +
                   " not supported (this reader: " + std::to_string(kFormatVersion) + ")");
  }
  if (len > kMaxHeaderBytes) throw LogError("log header length " + std::to_string(len) + " is implausible");
  std::vector<uint8_t> body(static_cast<size_t>(len) + 4);
  if (!src_->read(16, body.size(), body.data())) throw LogError("log header cut: file ends inside the header");
  uint32_t stored;
  std::memcpy(&stored, body.data() + len, 4);
  const uint32_t crc = crc32c(body.data(), len);
  if (crc != stored)
    throw LogError("log header CRC32C mismatch (stored " + hex(stored) + ", computed " + hex(crc) + ")");
  Cursor c{body.data(), len};
  header_.version = version;
  header_.robot = c.str("robot");
  header_.build = c.str("build");
  header_.config_hash = c.str("config hash");
  header_.idl_hash = c.str("IDL hash");
  header_.idl_text = c.str("IDL text");
  header_.start_wall_ns = c.get<uint64_t>("start time");
  header_.start_mono_ns = c.get<uint64_t>("start time");
  const uint32_t topics = c.get<uint32_t>("topic count");
  if (topics > 4096) throw LogError("log header: " + std::to_string(topics) + " topics is implausible");
  for (uint32_t k = 0; k < topics; ++k) {
    TopicInfo t;
    t.name = c.str("topic name");
    t.type = c.str("topic type");
    t.profile = c.str("topic profile");
    header_.topics.push_back(std::move(t));
  }
  pos_ = 16 + body.size();
}

std::string LogReader::topic_name(uint16_t id) const
{
  if (id == kStatsTopic) return "(logger stats)";
  if (id == kEventTopic) return "(logger events)";
  if (id < header_.topics.size()) return header_.topics[id].name;
  return "(topic " + std::to_string(id) + ")";
}

bool LogReader::try_block(uint64_t off, std::string& why)
{
  const uint64_t size = src_->size();
  uint8_t hb[kBlockHeaderBytes];
  if (!src_->read(off, kBlockHeaderBytes, hb)) {
    why = "cut inside a block header";
    return false;
  }
  const BlockHeader h = get_block_header(hb);
  if (h.magic != kBlockMagic) {
    why = "no block magic";
    return false;
  }
  if (h.compressed_bytes > kMaxBlockBytes || h.raw_bytes > kMaxBlockBytes) {
    why = "implausible block lengths (" + std::to_string(h.compressed_bytes) + " compressed, " +
          std::to_string(h.raw_bytes) + " raw)";
    return false;
  }
  if (off + kBlockHeaderBytes + h.compressed_bytes > size) {
    why = "cut: block needs " + std::to_string(h.compressed_bytes) + " payload bytes, file has " +
          std::to_string(size - off - kBlockHeaderBytes);
    return false;
  }
  compressed_.resize(h.compressed_bytes);
  if (!src_->read(off + kBlockHeaderBytes, h.compressed_bytes, compressed_.data())) {
    why = "read error";
    return false;
  }
  uint32_t crc = crc32c(hb, 32);
  crc = crc32c(compressed_.data(), compressed_.size(), crc);
  if (crc != h.crc) {
    why = "CRC32C mismatch (stored " + hex(h.crc) + ", computed " + hex(crc) + ")";
    return false;
  }
  size_t ulen = 0;
  const char* cp = reinterpret_cast<const char*>(compressed_.data());
  if (!snappy::GetUncompressedLength(cp, compressed_.size(), &ulen) || ulen != h.raw_bytes) {
    why = "Snappy length does not match the block header";
    return false;
  }
  // Validate before allocating: a few corrupt bytes must not make the reader ask for 64 MiB.
  if (!snappy::IsValidCompressedBuffer(cp, compressed_.size())) {
    why = "Snappy data corrupt";
    return false;
  }
  raw_.resize(ulen);
  if (!snappy::RawUncompress(cp, compressed_.size(), reinterpret_cast<char*>(raw_.data()))) {
    why = "Snappy data corrupt";
    return false;
  }
  records_.clear();
  size_t i = 0;
  while (i < raw_.size()) {
    if (raw_.size() - i < kRecordHeaderBytes) {
      why = "records do not fill the block exactly";
      return false;
    }
    Record r;
    r.header = get_record_header(raw_.data() + i);
    if (raw_.size() - i - kRecordHeaderBytes < r.header.length) {
      why = "a record runs past the end of its block";
      return false;
    }
    r.cdr = raw_.data() + i + kRecordHeaderBytes;
    i += kRecordHeaderBytes + r.header.length;
    records_.push_back(r);
  }
  if (records_.size() != h.records) {
    why = "block says " + std::to_string(h.records) + " records, has " + std::to_string(records_.size());
    return false;
  }
  block_ = h;
  block_offset_ = off;
  return true;
}

bool LogReader::next_block()
{
  records_.clear();
  if (done_) return false;
  const uint64_t size = src_->size();
  while (pos_ < size) {
    std::string why;
    if (try_block(pos_, why)) {
      pos_ += kBlockHeaderBytes + block_.compressed_bytes;
      good_blocks_++;
      return true;
    }
    // Bad block: look for the next one that checks out. None: the file was cut here.
    const uint64_t bad = pos_;
    uint64_t scan = pos_ + 1;
    bool found = false;
    uint8_t buf[4096];
    while (scan + 4 <= size && !found) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(sizeof buf, size - scan));
      if (!src_->read(scan, n, buf)) break;
      for (size_t k = 0; k + 4 <= n; ++k) {
        uint32_t m;
        std::memcpy(&m, buf + k, 4);
        if (m != kBlockMagic) continue;
        std::string why2;
        if (try_block(scan + k, why2)) {
          found = true;
          scan += k;
          break;
        }
      }
      if (!found) scan += n > 3 ? n - 3 : 1;
    }
    if (found) {
      skipped_blocks_++;
      issues_.push_back({bad, "block at byte " + std::to_string(bad) + ": " + why + "; skipped " +
                                  std::to_string(scan - bad) + " bytes to the next good block at byte " +
                                  std::to_string(scan)});
      pos_ = scan + kBlockHeaderBytes + block_.compressed_bytes;
      good_blocks_++;
      return true;
    }
    truncated_bytes_ = size - bad;
    issues_.push_back({bad, "file cut at byte " + std::to_string(bad) + " of " + std::to_string(size) + ": " + why +
                                "; the last " + std::to_string(size - bad) + " bytes are an incomplete block"});
    break;
  }
  done_ = true;
  records_.clear();
  return false;
}

void LogReader::for_each(const std::function<void(const Record&)>& fn)
{
  while (next_block()) {
    for (const auto& r : records_) fn(r);
  }
}

}  // namespace naostack::logger
