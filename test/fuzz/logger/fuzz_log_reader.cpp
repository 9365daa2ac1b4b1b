// libFuzzer target for the log reader: any bytes must give records or clear errors, never a
// crash, a hang or an allocation the input did not bound. Seeds: real logs written at start-up
// into $NAOSTACK_FUZZ_SEED_DIR (run.sh sets it).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "services/logger/log_reader.hpp"
#include "services/logger/log_writer.hpp"

using namespace naostack::logger;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  const char* dir = std::getenv("NAOSTACK_FUZZ_SEED_DIR");
  if (!dir || !*dir) return 0;
  std::filesystem::create_directories(dir);
  for (int k = 0; k < 3; ++k) {
    FileHeader h;
    h.robot = "fuzz";
    h.idl_text = "module nao {};";
    h.topics = {{"nao/sensors", "nao::SensorFrame", "logging"}, {"nao/thumbnail", "nao::Thumbnail", "logging"}};
    LogFileWriter w(256 + k * 512, 4096);
    if (!w.open(std::string(dir) + "/seed" + std::to_string(k) + ".nlog", h)) continue;
    for (uint32_t i = 0; i < 20; ++i) {
      std::vector<uint8_t> p(8 + i * 7, static_cast<uint8_t>(i));
      RecordHeader r;
      r.topic = static_cast<uint16_t>(i % 3 == 2 ? kStatsTopic : i % 2);
      r.length = static_cast<uint32_t>(p.size());
      r.receive_ns = i;
      w.add(r, p.data());
    }
    const auto stats = encode_stats(5, {{1, 2, 3}, {4, 5, 6}});
    RecordHeader s;
    s.topic = kStatsTopic;
    s.length = static_cast<uint32_t>(stats.size());
    w.add(s, stats.data());
    w.flush();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  try {
    LogReader r(memory_source(data, size));
    uint64_t sum = 0;
    r.for_each([&](const Record& rec) {
      // Touch every byte the reader claims is there.
      for (uint32_t i = 0; i < rec.header.length; ++i) sum += rec.cdr[i];
      (void)r.topic_name(rec.header.topic);
      if (rec.header.topic == kStatsTopic) {
        uint64_t stamp;
        std::vector<TopicCounts> c;
        decode_stats(rec.cdr, rec.header.length, stamp, c);
      }
    });
    for (const auto& i : r.issues()) sum += i.message.size();
    if (r.truncated_bytes() > size) __builtin_trap();  // cannot cut more than there is
    volatile uint64_t sink = sum;
    (void)sink;
  } catch (const LogError&) {
    // A clear error for a file that is not a log: fine.
  }
  return 0;
}
