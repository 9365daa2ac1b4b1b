// logger node (paper §4): logs every configured topic, as the CDR bytes that arrived, into the
// in-memory ring (no deserialization, no allocation, no blocking in the DDS threads), and both
// cameras as thumbnails (§4.2), in the game states game/state names; an idle-priority writer
// thread compresses and writes.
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

struct ThumbnailParams {
  int block_x, block_y;  // §4.2: blocks of macro-pixels
  double publish_hz;     // nao/thumbnail for the monitor; 0: off
};

// The node's parameters: the core's (options_table(), same keys) and the node's own.
struct NodeParams {
  LoggerOptions core;  // .file not read: made from directory and file
  std::string directory;
  std::string file;  // "": <robot>_<UTC time>.nlog
  std::string reader_profile;
  std::vector<std::string> topics;   // logged as they arrive
  std::vector<std::string> cameras;  // logged as thumbnails
  ThumbnailParams thumbnail;
  double full_image_hz;  // full camera images as well; 0: none
  bool gate;             // log only in log_states once game/state is heard
  std::vector<std::string> log_states;
};
const runtime::ParamTable<NodeParams>& node_table();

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
  void name_after_identity();
  void on_game_state(const nao::GameState& gs);
  void publish_thumbnail(const ThumbnailMeta& meta, const uint16_t* px, size_t n);

  NodeParams p_;
  std::string file_;
  std::string stamp_;  // of a file it named itself; empty: a configured file name
  std::unique_ptr<LoggerCore> core_;
  std::unique_ptr<RawParticipant> raw_;
  std::vector<std::unique_ptr<RawSink>> taps_;
  runtime::Publication<nao::Thumbnail>* thumb_pub_ = nullptr;
  runtime::Publication<nao::LoggerStatus>* status_pub_ = nullptr;
  std::mutex thumb_mu_;  // try-locked by the camera threads: a busy publisher skips, never waits
  nao::Thumbnail thumb_msg_;
  uint64_t thumb_period_ns_ = 0;
  uint64_t last_thumb_ns_ = 0;
  std::vector<int> log_states_;
  int last_state_ = -1;
};

}  // namespace naostack::logger
