// Whether a topic type may be shared as its C++ bytes (Fast DDS "plain": loans, zero-copy reads).
//
// A loaned sample is handed over as the struct's memory: a data-sharing reader reads it as the
// struct, every other reader (SHM or UDP transport, another host, Cyclone DDS) decodes the same
// bytes as CDR; and a zero-copy read takes a CDR payload as the struct. Both are right only where
// every member sits at the same offset in the struct as in its CDR encoding, and both are as long.
// fastddsgen 2.3 calls every type of fixed-size members plain, padding or not (MessageHeader is
// 12 bytes in CDR and 16 in C++, so every member after a header moves). The runtime registers a
// type as plain only where this check holds: a pattern-filled sample's CDR bytes, taken as the
// struct, compare equal to it member by member, and the CDR is sizeof bytes long.
#pragma once

#include <cstdint>
#include <string>

namespace nao::reflect {
struct TypeInfo;
}

namespace naostack::runtime {

struct LayoutCheck {
  bool generated_plain = false;   // what fastddsgen says
  bool same_bytes = false;        // a pattern-filled sample's CDR, taken as the struct, equals it
  uint32_t cdr_bytes = 0;         // that encoding's length, without the 4-byte encapsulation
  uint32_t first_difference = 0;  // the first byte where memory and CDR differ (== cdr_bytes when
                                  // none does; may point into padding)
  bool plain() const { return generated_plain && same_bytes; }
};

LayoutCheck check_layout(const nao::reflect::TypeInfo& type);

// check_layout(type).plain(), worked out once per process (a CameraImage check serializes two
// 600 KB samples; every participant registers the type).
bool offered_as_plain(const nao::reflect::TypeInfo& type);

}  // namespace naostack::runtime
