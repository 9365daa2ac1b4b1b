// A Foxglove WebSocket server (subprotocol foxglove.websocket.v1,
// https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md) on Boost.Beast, without DDS:
// channels are advertised to every client, each client subscribes to what it wants, and
// publish() hands a sample to the subscribed clients without ever waiting for a socket.
//
// One I/O thread serves every client; each client has one write in flight and a bounded queue.
// A client whose queue is full (it reads slower than the data comes) goes to latest-only: a new
// sample replaces the one still queued on the same channel (counted as dropped), until its queue
// has drained. So a slow client never slows publish(), DDS or the other clients.
//
// Log replay (the protocol's ranged playback): with `ranged_playback` the server info names the
// data's time range and playback control requests (play, pause, speed, seek) go to a handler;
// the player answers with playback_state() and sends time() as it goes.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace naostack::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

using ChannelId = uint32_t;
using Payload = std::shared_ptr<const std::vector<uint8_t>>;

struct Channel {
  std::string topic;            // "robot1/nao/sensors"
  std::string encoding;         // message encoding: "cdr", "json"
  std::string schema_name;      // "nao::SensorFrame", "foxglove.RawImage"
  std::string schema;           // the schema text
  std::string schema_encoding;  // "omgidl", "jsonschema"
};

struct ServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8765;  // 0: any free port (port() tells which)
  std::string name = "naostack";
  size_t max_queued_frames = 256;               // per client, before it goes latest-only
  size_t max_queued_bytes = 16u << 20;          // per client, before it goes latest-only
  bool time = false;                            // the server sends time messages (replay)
  bool ranged_playback = false;                 // playback control requests accepted (replay)
  uint64_t data_start_ns = 0, data_end_ns = 0;  // the data's time range (ranged playback)
};

struct PlaybackRequest {
  bool play = true;  // else pause
  float speed = 1;
  std::optional<uint64_t> seek_ns;
  std::string request_id;
};

enum class PlaybackStatus : uint8_t { playing = 0, paused = 1, buffering = 2, ended = 3 };

struct ServerStats {
  uint64_t clients = 0;          // connected now
  uint64_t frames_queued = 0;    // message data frames handed to clients' queues
  uint64_t frames_sent = 0;      // written to a socket
  uint64_t frames_dropped = 0;   // replaced while a client was latest-only
  uint64_t latest_only_now = 0;  // clients in latest-only mode now
};

class Server {
public:
  // Listens at once. Throws std::runtime_error naming address and port if it cannot.
  explicit Server(const ServerOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  uint16_t port() const;

  // Called (on the I/O thread) when a channel gets its first subscriber or loses its last one.
  void on_subscribed(std::function<void(ChannelId, bool subscribed)> fn);
  // Called (on the I/O thread) for each playback control request (ranged playback only).
  void on_playback(std::function<void(const PlaybackRequest&)> fn);

  ChannelId add_channel(const Channel& c);
  void remove_channel(ChannelId id);
  bool subscribed(ChannelId id) const;

  // Queues the sample for every client subscribed to the channel; never blocks on a socket.
  void publish(ChannelId id, uint64_t timestamp_ns, Payload payload);
  // Time message (the replay's current time) to every client.
  void time(uint64_t timestamp_ns);
  void playback_state(PlaybackStatus status, uint64_t current_ns, float speed, bool did_seek,
                      const std::string& request_id);
  // A status message to every client (level 0 info, 1 warning, 2 error).
  void status(int level, const std::string& message);

  ServerStats stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The binary playback control request (client opcode 3) without its opcode; nullopt if malformed.
std::optional<PlaybackRequest> parse_playback_request(const uint8_t* data, size_t n);

}  // namespace naostack::foxglove
