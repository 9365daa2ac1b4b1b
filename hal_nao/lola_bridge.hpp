// The LoLA cycle (issue 3): a client of LoLA's Unix socket that answers every sensor frame with
// one actuator map, runs the safety sequence, keeps frame statistics and hands each decoded
// frame to a sink (the node publishes it on nao/sensors). Plain C++ and POSIX, no DDS.
//
// Cycle path (one thread, SCHED_FIFO where permitted): poll -> recv -> decode -> safety ->
// encode -> send reply -> sink. It allocates nothing and takes no lock: commands arrive
// through triple buffers written by other threads, statistics leave through atomics.
//
// Connection: LoLA is the server. On failure or loss (socket closed, or silent for
// silence_reconnect_ms) the bridge reconnects with exponential backoff, reports it in the
// statistics, and restarts the safety sequence in Holding (never replays a stale command).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "hal_nao/lola_codec.hpp"
#include "hal_nao/safety.hpp"
#include "hal_nao/triple_buffer.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::lola {

// The bridge's parameters; keys, limits, units and meaning are bridge_table(), the values
// config/hal_nao.yaml. Durations in the file's milliseconds (the bridge converts them once).
struct BridgeConfig {
  std::string socket_path;
  BatteryOrder battery_order;
  SafetyConfig safety;
  double cycle_ms;
  double lost_frame_gap_cycles;     // a gap over this many cycles is a lost frame
  double body_disconnect_ms;        // a gap over this: body disconnected
  double silence_reconnect_ms;      // silent this long: drop the socket, reconnect
  double partial_frame_timeout_ms;  // rest of a frame not there after this: truncated
  double backoff_initial_ms;
  double backoff_max_ms;
  int realtime_priority;  // SCHED_FIFO priority of the cycle thread, 0: none
  int cpu;                // CPU the cycle thread is pinned to, -1: none
  bool lock_memory;       // mlockall(MCL_CURRENT | MCL_FUTURE)
};

// Keys, limits, units and meaning of BridgeConfig (config/hal_nao.yaml, naostack-node --describe).
const runtime::ParamTable<BridgeConfig>& bridge_table();

// Receives every decoded frame on the cycle thread, before the reply is sent. Must not block.
class FrameSink {
public:
  virtual ~FrameSink() = default;
  virtual void on_frame(const SensorFrame& frame, uint64_t receive_ns, uint64_t seq) = 0;
};

// A latency histogram written by one thread and read by others: 1 us bins up to 10 ms.
class LatencyHistogram {
public:
  static constexpr size_t kBins = 10000;
  void add(uint64_t ns);
  // Percentile in microseconds over everything added (q in 0..1); 0 if empty.
  double percentile_us(double q) const;
  uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  // Percentiles (us) of what was added since the last call with this window (the node's 1 Hz
  // status: the last second, not since start). 0 when nothing was added.
  struct Window {
    std::array<uint32_t, kBins + 1> last{};
  };
  void window_percentiles(Window& w, double& p50_us, double& p99_us) const;
  double max_us() const { return static_cast<double>(max_ns_.load(std::memory_order_relaxed)) * 1e-3; }
  void reset();

private:
  std::array<std::atomic<uint32_t>, kBins + 1> bins_{};
  std::atomic<uint64_t> count_{0};
  std::atomic<uint64_t> max_ns_{0};
};

struct BridgeStats {
  bool connected = false;
  uint64_t frames = 0;
  uint64_t lost_frames = 0;
  uint64_t body_disconnects = 0;
  uint64_t decode_errors = 0;
  std::array<uint64_t, static_cast<size_t>(DecodeError::kCount)> decode_errors_by_kind{};
  uint64_t truncated_frames = 0;  // part of a frame, rest never came (counted in decode_errors)
  uint64_t reconnects = 0;        // connections after the first
  uint64_t connect_failures = 0;
  uint64_t missed_replies = 0;     // frames whose reply could not be sent in full
  uint64_t rejected_commands = 0;  // JointCommands with non-finite values or stiffness outside 0..1
  uint64_t commands = 0;           // fresh commands the cycle used
  SafetyState safety_state = SafetyState::Holding;
  double reply_latency_p50_us = 0, reply_latency_p99_us = 0, reply_latency_max_us = 0;
  double publish_latency_p50_us = 0, publish_latency_p99_us = 0, publish_latency_max_us = 0;
  std::string last_error;
  bool realtime = false;  // SCHED_FIFO granted
  bool memory_locked = false;
};

class LolaBridge {
public:
  LolaBridge(const BridgeConfig& config, FrameSink* sink);
  ~LolaBridge();  // stop()
  LolaBridge(const LolaBridge&) = delete;
  LolaBridge& operator=(const LolaBridge&) = delete;

  void start();
  void stop();

  // From any one thread each (DDS handlers): the newest command wins.
  void set_joint_targets(const JointTargets& t);
  void set_leds(const ActuatorCommand& leds);  // only the LED arrays are used

  BridgeStats stats() const;
  LatencyHistogram& reply_latency() { return reply_latency_; }
  LatencyHistogram& publish_latency() { return publish_latency_; }
  const BridgeConfig& config() const { return config_; }

private:
  void run();
  void setup_thread();
  bool connect_once();
  void close_socket(const char* why);
  void on_connected();
  void handle_frame(const SensorFrame& frame, uint64_t receive_ns);
  void reply_empty();
  void send_reply(const uint8_t* data, size_t size);
  void error(const char* msg);
  bool sleep_interruptible(int64_t ns);

  BridgeConfig config_;
  // config_'s durations in nanoseconds, converted once.
  int64_t cycle_ns_, body_disconnect_ns_, silence_reconnect_ns_, partial_frame_timeout_ns_, backoff_initial_ns_,
      backoff_max_ns_;
  FrameSink* sink_;
  SensorDecoder decoder_;
  Safety safety_;
  TripleBuffer<JointTargets> joint_in_;
  TripleBuffer<ActuatorCommand> leds_in_;

  std::thread thread_;
  std::atomic<bool> stop_{false};
  int fd_ = -1;
  bool ever_connected_ = false;
  int64_t backoff_ns_ = 0;

  // Cycle-thread state, preallocated.
  std::array<uint8_t, 4 * kSensorFrameBytes> rx_{};
  size_t rx_len_ = 0;
  uint64_t partial_since_ns_ = 0;
  uint64_t last_frame_ns_ = 0;
  bool body_disconnected_ = false;
  bool first_frame_ = true;
  bool in_gap_ = false;         // counting lost frames since a gap (handle_frame)
  uint64_t gap_anchor_ns_ = 0;  // the frame before the gap
  uint64_t gap_frames_ = 0;     // frames come since then
  uint64_t seq_ = 0;
  SensorFrame frame_{};
  ActuatorCommand leds_{};  // the LEDs as last commanded
  ActuatorCommand out_{};   // the reply: LEDs, then what the safety sequence decides
  JointTargets fresh_{};
  std::array<uint8_t, kMaxActuatorBytes> tx_{};

  // Statistics (written by the cycle thread).
  std::atomic<bool> connected_{false};
  std::atomic<uint64_t> frames_{0}, lost_frames_{0}, body_disconnects_{0}, decode_errors_{0}, truncated_{0},
      reconnects_{0}, connect_failures_{0}, missed_replies_{0}, rejected_commands_{0}, commands_{0};
  std::array<std::atomic<uint64_t>, static_cast<size_t>(DecodeError::kCount)> errors_by_kind_{};
  std::atomic<uint8_t> safety_state_{static_cast<uint8_t>(SafetyState::Holding)};
  std::atomic<bool> realtime_{false}, memory_locked_{false};
  LatencyHistogram reply_latency_;
  LatencyHistogram publish_latency_;
  mutable std::mutex error_mu_;  // last_error only; the cycle thread only try_locks it
  std::array<char, 128> last_error_{};
};

}  // namespace naostack::lola
