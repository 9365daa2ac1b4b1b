// logger node (paper §4): logs every configured topic, as the CDR bytes that arrived, into the
// in-memory ring (no deserialization, no allocation, no blocking in the DDS threads), and both
// cameras as thumbnails (§4.2). An idle-priority writer thread compresses and writes.
//
// inputs   every topic of `topics` (raw, profile `reader_profile`: best effort, matches every
//          writer), the `cameras` (thumbnails; full images at full_image_hz), game/state (typed,
//          latched) for logging on/off by game state
// outputs  nao/thumbnail (logging profile, thumbnail.publish_hz), nao/logger_status (1 Hz)
// params   config/logger.yaml
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "services/logger/cdr_image.hpp"
#include "services/logger/logger_core.hpp"
#include "services/logger/raw_dds.hpp"
#include "services/runtime/node.hpp"

namespace naostack::logger {

class LoggerNode : public runtime::Node {
public:
  explicit LoggerNode(runtime::NodeContext& ctx);
  ~LoggerNode() override;

  LoggerStats stats() const { return core_->stats(); }
  const std::string& file() const { return file_; }

protected:
  void on_shutdown() override;

private:
  friend struct CameraTap;
  friend struct TopicTap;
  void publish_status();
  void on_game_state(const nao::GameState& gs);
  void publish_thumbnail(const ThumbnailMeta& meta, const uint16_t* px, size_t n);

  std::string file_;
  std::unique_ptr<LoggerCore> core_;
  std::unique_ptr<RawParticipant> raw_;
  std::vector<std::unique_ptr<RawSink>> taps_;
  runtime::Publication<nao::Thumbnail>* thumb_pub_ = nullptr;
  runtime::Publication<nao::LoggerStatus>* status_pub_ = nullptr;
  std::mutex thumb_mu_;  // try-locked by the camera threads: a busy publisher skips, never waits
  nao::Thumbnail thumb_msg_;
  uint64_t thumb_period_ns_ = 0;
  uint64_t last_thumb_ns_ = 0;
  bool gate_ = true;
  std::vector<int> log_states_;
  int last_state_ = -1;
};

}  // namespace naostack::logger
