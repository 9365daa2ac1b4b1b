// The replay side of the Foxglove bridge: a naostack log file served as channels of a
// foxglove::Server with the protocol's ranged playback (the data's time range in the server info,
// play / pause / speed / seek requests answered with the playback state, time messages as it goes).
//   <robot>/<topic>        cdr, the log's own IDL as omgidl schema: the channels naostack-log mcap writes
//   <robot>/foxglove/...   the foxglove.* channels of derived.hpp (thumbnails, annotations, scenes)
// Message timestamps are the records' wall-clock times as naostack-log mcap gives them
// (logtool::log_time_ns). A seek restarts reading at the file's start and skips what lies before
// the seek time (blocks are Snappy-compressed; skipping is decompression speed).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "monitor/foxglove/ws_server.hpp"
#include "services/logger/log_format.hpp"

namespace naostack::foxglove {

struct LogSpan {
  uint64_t start_ns = 0, end_ns = 0;  // first and last record's log time
  uint64_t records = 0;               // topic records (not the logger's own)
};

// Reads the file once: its header and time span. Throws logger::LogError naming the file.
LogSpan scan_log(const std::string& file, logger::FileHeader* header = nullptr);

struct PlayerStats {
  uint64_t sent = 0;   // records published
  uint64_t seeks = 0;  // seeks done
  bool ended = false;
};

class LogPlayer {
public:
  // server must have been made with ranged_playback and time, and the span of scan_log(file).
  // Starts paused at the log's start (play with a playback request, or play()).
  LogPlayer(Server& server, const std::string& file);
  ~LogPlayer();
  LogPlayer(const LogPlayer&) = delete;
  LogPlayer& operator=(const LogPlayer&) = delete;

  void play(float speed);
  PlayerStats stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace naostack::foxglove
