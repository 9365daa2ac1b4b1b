// Whether a topic type may be shared as its C++ bytes (Fast DDS "plain": loans, zero-copy reads).
//
// A loaned sample is handed over as the struct's memory: a data-sharing reader reads it as the
// struct, every other reader (UDP, another host, Cyclone DDS) decodes the same bytes as CDR; and a
// zero-copy read takes a CDR payload as the struct. Both are right only where the struct's memory
// is its CDR encoding byte for byte. fastddsgen calls a type plain when its last member ends at
// sizeof, and does not see padding inside it (a nested struct's tail: MessageHeader is 12 bytes
// in CDR, 16 in C++). The runtime registers a type as plain only where this check holds.
#pragma once

#include <cstdint>
#include <string>

namespace nao::reflect {
struct TypeInfo;
}

namespace naostack::runtime {

struct LayoutCheck {
  bool generated_plain = false;  // what fastddsgen says
  bool same_bytes = false;       // a pattern-filled sample's memory equals its CDR encoding
  uint32_t cdr_bytes = 0;        // that encoding's length, without the 4-byte encapsulation
  uint32_t first_difference = 0; // the first byte that differs (== cdr_bytes when none does)
  bool plain() const { return generated_plain && same_bytes; }
};

LayoutCheck check_layout(const nao::reflect::TypeInfo& type);

}  // namespace naostack::runtime
