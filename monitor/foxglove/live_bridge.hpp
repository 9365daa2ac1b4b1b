// The live side of the Foxglove bridge: every naostack topic of every robot (DDS partition), read
// raw from all partitions, as channels of a foxglove::Server.
//   <robot>/<topic>            cdr, the IDL as omgidl schema (as naostack-log mcap)
//   <robot>/foxglove/...       the foxglove.* channels of derived.hpp
// A robot's channels appear when DDS discovers its first writer of the topic and go when its last
// one is gone (removed, or its participant's lease ran out). A sample is copied only when a client
// subscribed to one of its channels; the foxglove.* conversions run on a thread of their own with
// one pending sample per channel, so the DDS receive threads only copy bytes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "monitor/foxglove/ws_server.hpp"

namespace naostack::foxglove {

struct LiveStats {
  uint64_t samples = 0;              // samples forwarded (cdr channels)
  uint64_t converted = 0;            // foxglove.* messages made
  uint64_t conversions_skipped = 0;  // a newer sample came before the converter took the last one
  uint64_t unknown_writer = 0;       // samples from a writer not (yet) discovered
  uint64_t malformed = 0;            // samples that did not decode for a conversion
  uint64_t robots = 0;               // robots with at least one writer now
  uint64_t channels = 0;             // channels advertised now
};

class LiveBridge {
public:
  // like: a participant whose domain and transports (QoS) the bridge's own participants copy.
  // idl_text: the IDL, sent as every cdr channel's schema. Throws std::runtime_error if a DDS
  // entity cannot be made.
  LiveBridge(eprosima::fastdds::dds::DomainParticipant* like, Server& server, const std::string& idl_text);
  ~LiveBridge();
  LiveBridge(const LiveBridge&) = delete;
  LiveBridge& operator=(const LiveBridge&) = delete;

  LiveStats stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace naostack::foxglove
