// libFuzzer target for the GameController parser: any datagram, both versions, any team.
// Properties checked (a crash or abort is a finding):
//   - parse never reads outside the input (ASan) and never misbehaves on UB (UBSan);
//   - an accepted packet has exactly its version's size, and encoding it gives the input back;
//   - the penalty counter never counts more penalties than packets fed.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "services/gamecontroller/gc_protocol.hpp"

using namespace naostack::gamecontroller;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  static PenaltyCounter counter;
  static uint64_t fed = 0;
  const uint8_t team = size > 0 ? data[size - 1] : 0;
  for (uint8_t version : {uint8_t{18}, uint8_t{20}}) {
    for (uint8_t t : {team, uint8_t{0}}) {
      const ParseResult r = parse(data, size, version, t);
      if (!r.ok()) {
        if (r.message.empty()) std::abort();
        continue;
      }
      if (size != packet_size(version)) std::abort();
      uint8_t out[256];
      if (encode(r.data, out, sizeof out) != size || std::memcmp(out, data, size) != 0) std::abort();
      counter.update(r.data);
      ++fed;
      for (int s = 0; s < 2; ++s)
        for (int i = 0; i < kMaxPlayers; ++i)
          if (counter.count(s, i) > fed) std::abort();
    }
  }
  if (auto rt = parse_return(data, size)) {
    const auto b = encode_return(*rt);
    // Floats may be NaN with any payload; compare bytes, not values.
    if (std::memcmp(b.data(), data, 8) != 0) std::abort();
  }
  return 0;
}
