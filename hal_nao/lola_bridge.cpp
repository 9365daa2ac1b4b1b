#include "hal_nao/lola_bridge.hpp"

#include "services/common/realtime/realtime.hpp"
#include "services/runtime/clock.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace naostack::lola {

// ---- LatencyHistogram -------------------------------------------------------------------

void LatencyHistogram::add(uint64_t ns)
{
  const uint64_t us = ns / 1000;
  const size_t bin = us < kBins ? static_cast<size_t>(us) : kBins;
  bins_[bin].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  uint64_t prev = max_ns_.load(std::memory_order_relaxed);
  while (ns > prev && !max_ns_.compare_exchange_weak(prev, ns, std::memory_order_relaxed)) {
  }
}

double LatencyHistogram::percentile_us(double q) const
{
  uint64_t total = 0;
  for (const auto& b : bins_) total += b.load(std::memory_order_relaxed);
  if (total == 0) return 0.0;
  const uint64_t rank = static_cast<uint64_t>(std::ceil(q * static_cast<double>(total)));
  uint64_t seen = 0;
  for (size_t i = 0; i <= kBins; ++i) {
    seen += bins_[i].load(std::memory_order_relaxed);
    if (seen >= rank && seen > 0) {
      // Upper edge of the bin: a conservative figure.
      return i < kBins ? static_cast<double>(i + 1) : max_us();
    }
  }
  return max_us();
}

void LatencyHistogram::window_percentiles(Window& w, double& p50_us, double& p99_us) const
{
  std::array<uint32_t, kBins + 1> diff;
  uint64_t total = 0;
  for (size_t i = 0; i <= kBins; ++i) {
    const uint32_t now = bins_[i].load(std::memory_order_relaxed);
    diff[i] = now >= w.last[i] ? now - w.last[i] : now;  // a reset in between: start over
    w.last[i] = now;
    total += diff[i];
  }
  p50_us = p99_us = 0.0;
  if (total == 0) return;
  const uint64_t r50 = static_cast<uint64_t>(std::ceil(0.5 * static_cast<double>(total)));
  const uint64_t r99 = static_cast<uint64_t>(std::ceil(0.99 * static_cast<double>(total)));
  uint64_t seen = 0;
  bool have50 = false;
  for (size_t i = 0; i <= kBins; ++i) {
    seen += diff[i];
    const double edge = i < kBins ? static_cast<double>(i + 1) : max_us();
    if (!have50 && seen >= r50) {
      p50_us = edge;
      have50 = true;
    }
    if (seen >= r99) {
      p99_us = edge;
      return;
    }
  }
}

void LatencyHistogram::reset()
{
  for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
}

// ---- Parameters --------------------------------------------------------------------------

namespace {
int64_t ms_to_ns(double ms)
{
  return static_cast<int64_t>(ms * 1e6);
}
}  // namespace

const runtime::ParamTable<BridgeConfig>& bridge_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<BridgeConfig>()
          .text("socket_path", &BridgeConfig::socket_path, {}, "LoLA's Unix socket (/tmp/robocup on the NAO V6)", true)
          .choice("battery_order", &BridgeConfig::battery_order, battery_order_names(),
                  "wire order of LoLA's Battery array: B-Human/HULKs/HTWK, or nao_lola's (DESIGN §6)")
          .number("cycle_ms", &BridgeConfig::cycle_ms, above(0), "ms", "LoLA's cycle (DESIGN §6: 12 ms, 83 Hz)")
          .number("lost_frame_gap_cycles", &BridgeConfig::lost_frame_gap_cycles, above(1), "cycles",
                  "a gap over this many cycles between frames starts a count of lost frames: LoLA's cycles "
                  "until its cadence is back, minus the frames that came (late ones are not lost)")
          .number("body_disconnect_ms", &BridgeConfig::body_disconnect_ms, above(0), "ms",
                  "no frame for longer than this: the body is disconnected (DESIGN §6)")
          .number("silence_reconnect_ms", &BridgeConfig::silence_reconnect_ms, above(0), "ms",
                  "no frame this long: close the socket and reconnect")
          .number("partial_frame_timeout_ms", &BridgeConfig::partial_frame_timeout_ms, above(0), "ms",
                  "rest of a started frame missing this long: a truncated frame")
          .number("backoff_initial_ms", &BridgeConfig::backoff_initial_ms, above(0), "ms",
                  "first reconnect delay, doubled after each failure")
          .number("backoff_max_ms", &BridgeConfig::backoff_max_ms, above(0), "ms", "longest reconnect delay")
          .number("realtime_priority", &BridgeConfig::realtime_priority, in(0, 99), "",
                  "SCHED_FIFO priority of the cycle thread; 0: normal scheduling")
          .number("cycle_cpu", &BridgeConfig::cpu, at_least(-1), "", "CPU the cycle thread is pinned to; -1: any")
          .flag("lock_memory", &BridgeConfig::lock_memory, "mlockall at start, so the cycle never page-faults")
          .nested("safety.", &BridgeConfig::safety, safety_table())
          .rule("backoff_max_ms", [](const BridgeConfig& c) {
            return c.backoff_max_ms >= c.backoff_initial_ms ? "" : "must be at least backoff_initial_ms";
          });
  return t;
}

// ---- LolaBridge -------------------------------------------------------------------------

LolaBridge::LolaBridge(const BridgeConfig& config, FrameSink* sink)
    : config_(config), cycle_ns_(ms_to_ns(config.cycle_ms)), body_disconnect_ns_(ms_to_ns(config.body_disconnect_ms)),
      silence_reconnect_ns_(ms_to_ns(config.silence_reconnect_ms)),
      partial_frame_timeout_ns_(ms_to_ns(config.partial_frame_timeout_ms)),
      backoff_initial_ns_(ms_to_ns(config.backoff_initial_ms)), backoff_max_ns_(ms_to_ns(config.backoff_max_ms)),
      sink_(sink), decoder_(config.battery_order), safety_(config.safety), backoff_ns_(backoff_initial_ns_)
{
  if (config_.socket_path.size() >= sizeof(sockaddr_un::sun_path)) {
    throw std::invalid_argument("hal_nao: socket path '" + config_.socket_path + "' is longer than " +
                                std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes");
  }
}

LolaBridge::~LolaBridge()
{
  stop();
}

void LolaBridge::start()
{
  if (thread_.joinable()) return;
  if (config_.lock_memory) {
    // Page faults in the cycle would cost milliseconds; lock what is mapped and what will be.
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      memory_locked_ = true;
    } else {
      std::fprintf(stderr,
                   "hal_nao: warning: mlockall not permitted (%s): the LoLA cycle may page-fault; "
                   "raise 'ulimit -l' or grant CAP_IPC_LOCK\n",
                   std::strerror(errno));
    }
  }
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void LolaBridge::stop()
{
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  connected_ = false;
}

void LolaBridge::set_joint_targets(const JointTargets& t)
{
  if (!valid(t)) {
    rejected_commands_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  joint_in_.write(t);
}

void LolaBridge::set_leds(const ActuatorCommand& leds)
{
  leds_in_.write(leds);
}

BridgeStats LolaBridge::stats() const
{
  BridgeStats s;
  s.connected = connected_.load();
  s.frames = frames_.load();
  s.lost_frames = lost_frames_.load();
  s.body_disconnects = body_disconnects_.load();
  s.decode_errors = decode_errors_.load();
  for (size_t i = 0; i < s.decode_errors_by_kind.size(); ++i) s.decode_errors_by_kind[i] = errors_by_kind_[i].load();
  s.truncated_frames = truncated_.load();
  s.reconnects = reconnects_.load();
  s.connect_failures = connect_failures_.load();
  s.missed_replies = missed_replies_.load();
  s.rejected_commands = rejected_commands_.load();
  s.commands = commands_.load();
  s.safety_state = static_cast<SafetyState>(safety_state_.load());
  s.reply_latency_p50_us = reply_latency_.percentile_us(0.5);
  s.reply_latency_p99_us = reply_latency_.percentile_us(0.99);
  s.reply_latency_max_us = reply_latency_.max_us();
  s.publish_latency_p50_us = publish_latency_.percentile_us(0.5);
  s.publish_latency_p99_us = publish_latency_.percentile_us(0.99);
  s.publish_latency_max_us = publish_latency_.max_us();
  {
    std::lock_guard lock(error_mu_);
    s.last_error = last_error_.data();
  }
  s.realtime = realtime_.load();
  s.memory_locked = memory_locked_.load();
  return s;
}

void LolaBridge::error(const char* msg)
{
  // Never wait for a reader of the statistics: if one holds the lock, this message is lost.
  if (error_mu_.try_lock()) {
    std::snprintf(last_error_.data(), last_error_.size(), "%s", msg);
    error_mu_.unlock();
  }
}

void LolaBridge::setup_thread()
{
  pthread_setname_np(pthread_self(), "hal_lola_cycle");
  if (config_.realtime_priority > 0) {
    const std::string refused = realtime::set_fifo(config_.realtime_priority);
    realtime_ = refused.empty();
    if (!realtime_) {
      std::fprintf(stderr, "hal_nao: warning: %s; the LoLA cycle runs at normal priority\n", refused.c_str());
    }
  }
  const std::string not_pinned = realtime::pin_to_cpu(config_.cpu);
  if (!not_pinned.empty()) {
    std::fprintf(stderr, "hal_nao: warning: cycle_cpu: %s; the LoLA cycle runs on any CPU\n", not_pinned.c_str());
  }
}

bool LolaBridge::sleep_interruptible(int64_t ns)
{
  const uint64_t until = runtime::now_ns() + static_cast<uint64_t>(ns);
  while (!stop_) {
    const uint64_t now = runtime::now_ns();
    if (now >= until) return true;
    const uint64_t step = std::min<uint64_t>(until - now, 10'000'000);
    timespec ts{static_cast<time_t>(step / 1000000000ull), static_cast<long>(step % 1000000000ull)};
    nanosleep(&ts, nullptr);
  }
  return false;
}

bool LolaBridge::connect_once()
{
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, config_.socket_path.c_str(), config_.socket_path.size() + 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(fd);
    char msg[160];
    std::snprintf(msg, sizeof(msg), "cannot connect to LoLA at %s: %s", config_.socket_path.c_str(),
                  std::strerror(err));
    if (connect_failures_.load() == 0 || backoff_ns_ == backoff_initial_ns_) {
      std::fprintf(stderr, "hal_nao: %s; retrying with backoff up to %.1f s\n", msg,
                   static_cast<double>(backoff_max_ns_) * 1e-9);
    }
    error(msg);
    return false;
  }
  fd_ = fd;
  return true;
}

void LolaBridge::on_connected()
{
  if (ever_connected_) reconnects_.fetch_add(1, std::memory_order_relaxed);
  std::fprintf(stderr, "hal_nao: connected to LoLA at %s%s\n", config_.socket_path.c_str(),
               ever_connected_ ? " (reconnected; starting in the safe state)" : "");
  ever_connected_ = true;
  backoff_ns_ = backoff_initial_ns_;
  connected_ = true;
  rx_len_ = 0;
  last_frame_ns_ = runtime::now_ns();
  first_frame_ = true;
  in_gap_ = false;
  body_disconnected_ = false;
  // Start from the safe state: hold what is measured; a command from before is stale.
  safety_.reset();
  joint_in_.discard();
  safety_state_ = static_cast<uint8_t>(safety_.state());
}

void LolaBridge::close_socket(const char* why)
{
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  connected_ = false;
  std::fprintf(stderr, "hal_nao: %s; reconnecting\n", why);
  error(why);
}

void LolaBridge::send_reply(const uint8_t* data, size_t size)
{
  const ssize_t n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n != static_cast<ssize_t>(size)) {
    // A partial reply would desynchronise LoLA's stream as badly as none; both are missed.
    missed_replies_.fetch_add(1, std::memory_order_relaxed);
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      char msg[128];
      std::snprintf(msg, sizeof(msg), "sending the reply to LoLA failed: %s", std::strerror(errno));
      close_socket(msg);
    } else {
      error("LoLA's socket buffer is full: reply dropped");
    }
  }
}

void LolaBridge::reply_empty()
{
  // An empty map changes nothing (LoLA keeps the last command) and still answers the frame.
  static constexpr uint8_t kEmptyMap = 0x80;
  send_reply(&kEmptyMap, 1);
}

void LolaBridge::handle_frame(const SensorFrame& frame, uint64_t receive_ns)
{
  if (!first_frame_) {
    const int64_t gap = static_cast<int64_t>(receive_ns - last_frame_ns_);
    const double cycle = static_cast<double>(cycle_ns_);
    const double max_gap = config_.lost_frame_gap_cycles * cycle;
    // Lost frames are the ones LoLA never delivered. A gap starts a count; it ends at the first
    // frame back on LoLA's cadence (not queued right behind the one before): LoLA's cycles from
    // the frame before the gap to there, minus the frames that came. A frame that only came late
    // (this thread woke late, or the sender sent late) and the frames queued behind it came and
    // were answered: they are not lost, and a late reply counts as missed where it is one.
    if (in_gap_ && static_cast<double>(gap) >= 0.5 * cycle) {
      const bool gap_again = static_cast<double>(gap) > max_gap;  // this frame is late too
      const uint64_t end_ns = gap_again ? last_frame_ns_ : receive_ns;
      const int64_t came = static_cast<int64_t>(gap_frames_) + (gap_again ? 0 : 1);
      const int64_t cycles = std::llround(static_cast<double>(end_ns - gap_anchor_ns_) / cycle);
      if (cycles > came) lost_frames_.fetch_add(static_cast<uint64_t>(cycles - came), std::memory_order_relaxed);
      in_gap_ = false;
    } else if (in_gap_) {
      ++gap_frames_;  // queued behind the late one
    }
    if (!in_gap_ && static_cast<double>(gap) > max_gap) {
      in_gap_ = true;
      gap_anchor_ns_ = last_frame_ns_;
      gap_frames_ = 1;
    }
    if (gap > body_disconnect_ns_ && !body_disconnected_) {
      body_disconnects_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  first_frame_ = false;
  body_disconnected_ = false;
  last_frame_ns_ = receive_ns;
  frames_.fetch_add(1, std::memory_order_relaxed);
  ++seq_;

  const bool fresh = joint_in_.read(fresh_);
  if (fresh) commands_.fetch_add(1, std::memory_order_relaxed);
  leds_in_.read(leds_);
  out_.chest = leds_.chest;
  out_.l_ear = leds_.l_ear;
  out_.r_ear = leds_.r_ear;
  out_.l_eye = leds_.l_eye;
  out_.r_eye = leds_.r_eye;
  out_.l_foot = leds_.l_foot;
  out_.r_foot = leds_.r_foot;
  out_.skull = leds_.skull;
  const SafetyState s = safety_.step(receive_ns, frame.position_rad, fresh ? &fresh_ : nullptr, out_);
  safety_state_.store(static_cast<uint8_t>(s), std::memory_order_relaxed);

  // Publish first: the consumers of nao/sensors (motion, perception) wait for it, LoLA's reply
  // has the rest of the 12 ms cycle, and the command it carries is the same either way. Replying
  // first put LoLA's own thread (woken by the reply, above this one) between frame and publish.
  if (sink_) sink_->on_frame(frame, receive_ns, seq_);
  publish_latency_.add(runtime::now_ns() - receive_ns);

  const size_t n = encode_actuators(out_, kAllActuators, tx_.data(), tx_.size());
  send_reply(tx_.data(), n);
  reply_latency_.add(runtime::now_ns() - receive_ns);
}

void LolaBridge::run()
{
  setup_thread();
  while (!stop_) {
    if (fd_ < 0) {
      if (!connect_once()) {
        connect_failures_.fetch_add(1, std::memory_order_relaxed);
        sleep_interruptible(backoff_ns_);
        backoff_ns_ = std::min(backoff_ns_ * 2, backoff_max_ns_);
        continue;
      }
      on_connected();
    }

    // Wait for bytes, at most until the next thing that is due: the rest of a partial frame,
    // the body-disconnect mark, the reconnect mark; and 100 ms to look at stop_.
    uint64_t now = runtime::now_ns();
    int64_t wait = 100'000'000;
    const int64_t since_frame = static_cast<int64_t>(now - last_frame_ns_);
    if (rx_len_ > 0) {
      wait = std::min<int64_t>(wait, partial_frame_timeout_ns_ - static_cast<int64_t>(now - partial_since_ns_));
    }
    if (!body_disconnected_) wait = std::min<int64_t>(wait, body_disconnect_ns_ - since_frame);
    wait = std::min<int64_t>(wait, silence_reconnect_ns_ - since_frame);
    if (wait < 0) wait = 0;
    pollfd pfd{fd_, POLLIN, 0};
    timespec ts{static_cast<time_t>(wait / 1000000000), static_cast<long>(wait % 1000000000)};
    const int pr = ::ppoll(&pfd, 1, &ts, nullptr);
    now = runtime::now_ns();

    if (pr > 0) {
      const ssize_t n = ::recv(fd_, rx_.data() + rx_len_, rx_.size() - rx_len_, MSG_DONTWAIT);
      if (n == 0) {
        close_socket("LoLA closed the socket");
        continue;
      }
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
        char msg[128];
        std::snprintf(msg, sizeof(msg), "reading from LoLA failed: %s", std::strerror(errno));
        close_socket(msg);
        continue;
      }
      if (rx_len_ == 0) partial_since_ns_ = now;
      rx_len_ += static_cast<size_t>(n);
      // Decode every complete frame in the buffer, in order; each gets its reply.
      while (rx_len_ > 0 && fd_ >= 0) {
        const DecodeResult r = decoder_.decode(rx_.data(), rx_len_, frame_);
        if (r.error == DecodeError::Incomplete) {
          if (rx_len_ == rx_.size()) {
            // Four frames' worth and still no end: not LoLA's stream. Start over.
            decode_errors_.fetch_add(1, std::memory_order_relaxed);
            errors_by_kind_[static_cast<size_t>(DecodeError::Malformed)].fetch_add(1, std::memory_order_relaxed);
            error("sensor frame: no complete msgpack object in 3584 bytes");
            reply_empty();
            rx_len_ = 0;
          }
          break;
        }
        if (r.ok()) {
          handle_frame(frame_, now);
          std::memmove(rx_.data(), rx_.data() + r.consumed, rx_len_ - r.consumed);
          rx_len_ -= r.consumed;
          partial_since_ns_ = now;
          continue;
        }
        // A bad frame: count and name it, answer it (empty map: LoLA keeps the last command),
        // and resynchronise by dropping what is buffered; frames arrive 12 ms apart, so the
        // next read starts at a frame boundary.
        decode_errors_.fetch_add(1, std::memory_order_relaxed);
        errors_by_kind_[static_cast<size_t>(r.error)].fetch_add(1, std::memory_order_relaxed);
        char msg[128];
        error(describe(r, msg, sizeof(msg)));
        reply_empty();
        rx_len_ = 0;
        break;
      }
      continue;
    }

    // Timed out: something is overdue.
    if (rx_len_ > 0 && static_cast<int64_t>(now - partial_since_ns_) >= partial_frame_timeout_ns_) {
      decode_errors_.fetch_add(1, std::memory_order_relaxed);
      errors_by_kind_[static_cast<size_t>(DecodeError::Incomplete)].fetch_add(1, std::memory_order_relaxed);
      truncated_.fetch_add(1, std::memory_order_relaxed);
      char msg[128];
      std::snprintf(msg, sizeof(msg), "sensor frame truncated: %zu of %zu bytes", rx_len_, kSensorFrameBytes);
      error(msg);
      reply_empty();
      rx_len_ = 0;
    }
    const int64_t silent = static_cast<int64_t>(now - last_frame_ns_);
    if (!body_disconnected_ && silent >= body_disconnect_ns_) {
      body_disconnected_ = true;
      body_disconnects_.fetch_add(1, std::memory_order_relaxed);
      char msg[96];
      std::snprintf(msg, sizeof(msg), "no LoLA frame for %lld ms: body disconnected",
                    static_cast<long long>(body_disconnect_ns_ / 1000000));
      error(msg);
    }
    if (silent >= silence_reconnect_ns_) {
      char msg[128];
      std::snprintf(msg, sizeof(msg), "LoLA silent for %lld ms", static_cast<long long>(silent / 1000000));
      close_socket(msg);
    }
  }
}

}  // namespace naostack::lola
