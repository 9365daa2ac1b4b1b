// The foxglove.* channels made from a robot's naostack topics (messages.hpp says how), for the
// live bridge and the log player alike:
//   <robot>/foxglove/<camera>/thumbnail              foxglove.RawImage from nao/thumbnail
//   <robot>/foxglove/<camera>/image                  foxglove.RawImage from nao/camera/<camera>
//   <robot>/foxglove/<camera>/annotations            foxglove.ImageAnnotations (field boundary and
//   <robot>/foxglove/<camera>/thumbnail_annotations  visual obstacles) on the image / the thumbnail
//   <robot>/foxglove/obstacles                       foxglove.SceneUpdate from nao/obstacle_model
//   <robot>/foxglove/ground_truth                    foxglove.SceneUpdate from sim/ground_truth
// The annotation channels come with nao/field_boundary; visual obstacles are drawn on them.
// Thread-safe: channels are made and removed on one thread while samples convert on another.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "monitor/foxglove/ws_server.hpp"

namespace naostack::foxglove {

struct DerivedStats {
  uint64_t converted = 0;  // foxglove.* messages made
  uint64_t malformed = 0;  // samples that did not decode
};

class Derived {
public:
  explicit Derived(Server& server);
  ~Derived();

  // Makes the foxglove.* channels of a robot's topic (none for most topics) and returns them.
  std::vector<ChannelId> add(const std::string& robot, const std::string& topic);
  // Removes what add() made for that robot's topic.
  void remove(const std::string& robot, const std::string& topic, const std::vector<ChannelId>& channels);
  // Whether a sample of the topic would feed a subscribed channel (`channels`: what add() gave).
  bool wanted(const std::string& robot, const std::string& topic, const std::vector<ChannelId>& channels) const;
  // Decodes one sample (CDR of type `type`) and publishes what it makes, stamped timestamp_ns.
  void convert(const std::string& robot, const std::string& topic, const std::string& type, const Payload& cdr,
               const std::vector<ChannelId>& channels, uint64_t timestamp_ns);

  DerivedStats stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace naostack::foxglove
