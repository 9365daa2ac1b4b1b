#include "services/logger/log_format.hpp"

#include <cstring>

#include "services/logger/crc32c.hpp"

namespace naostack::logger {
namespace {

template <class T> void put(uint8_t* d, T v)
{
  std::memcpy(d, &v, sizeof v);
}
template <class T> T get(const uint8_t* s)
{
  T v;
  std::memcpy(&v, s, sizeof v);
  return v;
}
template <class T> void append(std::vector<uint8_t>& o, T v)
{
  const size_t n = o.size();
  o.resize(n + sizeof v);
  std::memcpy(o.data() + n, &v, sizeof v);
}
void append_str(std::vector<uint8_t>& o, const std::string& s)
{
  append<uint32_t>(o, static_cast<uint32_t>(s.size()));
  o.insert(o.end(), s.begin(), s.end());
}

}  // namespace

std::vector<uint8_t> encode_header(const FileHeader& h)
{
  std::vector<uint8_t> body;
  append_str(body, h.robot);
  append_str(body, h.build);
  append_str(body, h.config_hash);
  append_str(body, h.idl_hash);
  append_str(body, h.idl_text);
  append<uint64_t>(body, h.start_wall_ns);
  append<uint64_t>(body, h.start_mono_ns);
  append<uint32_t>(body, static_cast<uint32_t>(h.topics.size()));
  for (const auto& t : h.topics) {
    append_str(body, t.name);
    append_str(body, t.type);
    append_str(body, t.profile);
  }
  std::vector<uint8_t> out(kFileMagic, kFileMagic + 8);
  append<uint32_t>(out, h.version);
  append<uint32_t>(out, static_cast<uint32_t>(body.size()));
  out.insert(out.end(), body.begin(), body.end());
  append<uint32_t>(out, crc32c(body.data(), body.size()));
  return out;
}

void put_record_header(uint8_t* d, const RecordHeader& h)
{
  put(d, h.topic);
  put(d + 2, h.flags);
  put(d + 4, h.length);
  put(d + 8, h.receive_ns);
  put(d + 16, h.source_ns);
}

RecordHeader get_record_header(const uint8_t* s)
{
  RecordHeader h;
  h.topic = get<uint16_t>(s);
  h.flags = get<uint16_t>(s + 2);
  h.length = get<uint32_t>(s + 4);
  h.receive_ns = get<uint64_t>(s + 8);
  h.source_ns = get<uint64_t>(s + 16);
  return h;
}

void put_block_header(uint8_t* d, const BlockHeader& h)
{
  put(d, h.magic);
  put(d + 4, h.compressed_bytes);
  put(d + 8, h.raw_bytes);
  put(d + 12, h.records);
  put(d + 16, h.first_receive_ns);
  put(d + 24, h.last_receive_ns);
  put(d + 32, h.crc);
  put(d + 36, h.reserved);
}

BlockHeader get_block_header(const uint8_t* s)
{
  BlockHeader h;
  h.magic = get<uint32_t>(s);
  h.compressed_bytes = get<uint32_t>(s + 4);
  h.raw_bytes = get<uint32_t>(s + 8);
  h.records = get<uint32_t>(s + 12);
  h.first_receive_ns = get<uint64_t>(s + 16);
  h.last_receive_ns = get<uint64_t>(s + 24);
  h.crc = get<uint32_t>(s + 32);
  h.reserved = get<uint32_t>(s + 36);
  return h;
}

std::vector<uint8_t> encode_stats(uint64_t stamp_ns, const std::vector<TopicCounts>& counts)
{
  std::vector<uint8_t> o;
  o.reserve(12 + counts.size() * 24);
  append<uint64_t>(o, stamp_ns);
  append<uint32_t>(o, static_cast<uint32_t>(counts.size()));
  for (const auto& c : counts) {
    append<uint64_t>(o, c.received);
    append<uint64_t>(o, c.dropped);
    append<uint64_t>(o, c.logged);
  }
  return o;
}

bool decode_stats(const uint8_t* p, size_t n, uint64_t& stamp_ns, std::vector<TopicCounts>& counts)
{
  if (n < 12) return false;
  stamp_ns = get<uint64_t>(p);
  const uint32_t k = get<uint32_t>(p + 8);
  if (n != 12 + static_cast<size_t>(k) * 24) return false;
  counts.resize(k);
  for (uint32_t i = 0; i < k; ++i) {
    const uint8_t* q = p + 12 + i * 24;
    counts[i] = {get<uint64_t>(q), get<uint64_t>(q + 8), get<uint64_t>(q + 16)};
  }
  return true;
}

}  // namespace naostack::logger
