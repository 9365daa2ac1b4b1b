#include "sim/lola/lola_simulator.hpp"

#include "services/common/realtime/realtime.hpp"
#include "services/runtime/clock.hpp"
#include "sim/lola/lola_frames.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <msgpack.hpp>

namespace naostack::lola_sim {

using namespace naostack::lola;

namespace {

void sleep_until(uint64_t t_ns)
{
  timespec ts{static_cast<time_t>(t_ns / 1000000000ull), static_cast<long>(t_ns % 1000000000ull)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;
constexpr double kRobotMassKg = 5.3;
// Frames the serving thread sends at once when it woke late; further behind, it starts over.
constexpr uint64_t kMaxBacklogFrames = 8;

}  // namespace

std::array<float, kJointCount> standing_pose()
{
  std::array<float, kJointCount> p{};
  // Arms hanging, knees slightly bent (B-Human's stand: hip -23 deg, knee 46 deg, ankle -23 deg).
  p[LShoulderPitch] = 1.57f;
  p[LShoulderRoll] = 0.12f;
  p[LElbowYaw] = -1.57f;
  p[LElbowRoll] = -0.05f;
  p[RShoulderPitch] = 1.57f;
  p[RShoulderRoll] = -0.12f;
  p[RElbowYaw] = 1.57f;
  p[RElbowRoll] = 0.05f;
  p[LHipPitch] = -0.4f;
  p[LKneePitch] = 0.8f;
  p[LAnklePitch] = -0.4f;
  p[RHipPitch] = -0.4f;
  p[RKneePitch] = 0.8f;
  p[RAnklePitch] = -0.4f;
  return p;
}

Obstacle parse_obstacle(const std::string& text)
{
  Obstacle o;
  double v[3] = {0, 0, 0.1};
  size_t n = 0;
  size_t pos = 0;
  while (pos <= text.size() && n < 4) {
    const size_t c = text.find(',', pos);
    const std::string part = text.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    if (n == 3) throw std::invalid_argument("obstacle '" + text + "': expected x,y[,radius] in metres");
    try {
      size_t used = 0;
      v[n] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw std::invalid_argument("obstacle '" + text + "': '" + part + "' is not a number (expected x,y[,radius])");
    }
    ++n;
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  if (n < 2) throw std::invalid_argument("obstacle '" + text + "': expected x,y[,radius] in metres");
  if (!(v[2] > 0)) throw std::invalid_argument("obstacle '" + text + "': radius must be positive");
  o.x_m = v[0];
  o.y_m = v[1];
  o.radius_m = v[2];
  return o;
}

std::array<float, 2> sonar_from_obstacles(const std::vector<Obstacle>& obstacles, double max_m)
{
  // DESIGN.md §6: 90 degree cones, axes +-22.5 degrees, transducers at (50.7, +-37.85) mm.
  static constexpr double kHalfOpening = 45.0 * kPi / 180.0;
  static constexpr double kAxis[2] = {22.5 * kPi / 180.0, -22.5 * kPi / 180.0};
  static constexpr double kPos[2][2] = {{0.0507, 0.03785}, {0.0507, -0.03785}};
  std::array<float, 2> out{static_cast<float>(max_m), static_cast<float>(max_m)};
  for (int s = 0; s < 2; ++s) {
    double best = max_m;
    for (const auto& o : obstacles) {
      const double dx = o.x_m - kPos[s][0];
      const double dy = o.y_m - kPos[s][1];
      const double d = std::hypot(dx, dy);
      if (d <= o.radius_m) {
        best = 0.0;
        continue;
      }
      // The obstacle is seen if any part of it lies in the cone: its angular half-width widens
      // the cone.
      double bearing = std::atan2(dy, dx) - kAxis[s];
      while (bearing > kPi) bearing -= 2 * kPi;
      while (bearing < -kPi) bearing += 2 * kPi;
      const double half_width = std::asin(std::min(1.0, o.radius_m / d));
      if (std::fabs(bearing) <= kHalfOpening + half_width) best = std::min(best, d - o.radius_m);
    }
    out[s] = static_cast<float>(best);
  }
  return out;
}

struct LolaSimulator::Impl {
  explicit Impl(const LolaSimOptions& o) : rng(o.seed) {}

  int listen_fd = -1;
  int client_fd = -1;
  std::thread thread;

  mutable std::mutex mu;  // everything below
  JointState joints;
  ActuatorState actuators;
  SensorValues sensors;
  LolaSimStats stats;
  std::vector<uint32_t> latency_us;  // every reply latency since reset, microseconds
  double battery_charge = 1.0;
  double battery_temperature = 30.0;

  // Fault requests (any thread).
  std::atomic<bool> drop{false};
  std::atomic<int64_t> stall_ns{0};
  std::atomic<int> malformed{0};
  std::atomic<int> truncated{0};

  // Simulator thread only.
  std::mt19937 rng;
  msgpack::unpacker unpacker;
  bool awaiting_reply = false;
  uint64_t sent_ns = 0;
  uint64_t stall_until = 0;
  msgpack::sbuffer frame;
};

LolaSimulator::LolaSimulator(LolaSimOptions options, LolaWorld* world)
    : options_(std::move(options)), world_(world), impl_(std::make_unique<Impl>(options_))
{
  auto& j = impl_->joints;
  bool zero = true;
  for (float v : options_.initial_position_rad) zero = zero && v == 0.0f;
  const auto start = (zero && options_.use_standing_pose) ? standing_pose() : options_.initial_position_rad;
  j.position_rad = start;
  j.commanded_position_rad = start;
  j.temperature_c.fill(static_cast<float>(options_.ambient_c));
  impl_->battery_charge = options_.battery_start;
  impl_->battery_temperature = options_.ambient_c;
}

LolaSimulator::~LolaSimulator()
{
  stop();
}

void LolaSimulator::start()
{
  if (running_) return;
  if (options_.socket_path.size() >= sizeof(sockaddr_un::sun_path)) {
    throw std::runtime_error("lola_sim: socket path '" + options_.socket_path + "' is too long");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error(std::string("lola_sim: socket: ") + std::strerror(errno));
  ::unlink(options_.socket_path.c_str());  // a stale socket file from a previous run
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, options_.socket_path.c_str(), options_.socket_path.size() + 1);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 || ::listen(fd, 4) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error("lola_sim: cannot serve " + options_.socket_path + ": " + std::strerror(err));
  }
  impl_->listen_fd = fd;
  running_ = true;
  impl_->thread = std::thread([this] { run(); });
}

void LolaSimulator::stop()
{
  if (!running_.exchange(false)) return;
  if (impl_->thread.joinable()) impl_->thread.join();
  if (impl_->client_fd >= 0) ::close(impl_->client_fd);
  impl_->client_fd = -1;
  if (impl_->listen_fd >= 0) ::close(impl_->listen_fd);
  impl_->listen_fd = -1;
  ::unlink(options_.socket_path.c_str());
  std::lock_guard lock(impl_->mu);
  impl_->stats.client_connected = false;
}

JointState LolaSimulator::joints() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->joints;
}

ActuatorState LolaSimulator::actuators() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->actuators;
}

SensorValues LolaSimulator::last_sensors() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->sensors;
}

LolaSimStats LolaSimulator::stats() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->stats;
}

LatencySummary LolaSimulator::reply_latency() const
{
  std::vector<uint32_t> v;
  {
    std::lock_guard lock(impl_->mu);
    v = impl_->latency_us;
  }
  LatencySummary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1);
    return static_cast<double>(v[i]);
  };
  s.p50_us = at(0.5);
  s.p99_us = at(0.99);
  s.max_us = static_cast<double>(v.back());
  return s;
}

void LolaSimulator::reset_latency()
{
  std::lock_guard lock(impl_->mu);
  impl_->latency_us.clear();
}

void LolaSimulator::drop_client()
{
  impl_->drop = true;
}
void LolaSimulator::stall(std::chrono::nanoseconds d)
{
  impl_->stall_ns = d.count();
}
void LolaSimulator::send_malformed(int frames)
{
  impl_->malformed = frames;
}
void LolaSimulator::send_truncated(int frames)
{
  impl_->truncated = frames;
}

// ---- the serving thread -----------------------------------------------------------------

void LolaSimulator::run()
{
  Impl& m = *impl_;
  pthread_setname_np(pthread_self(), "lola_sim");
  if (const std::string refused = realtime::set_fifo(options_.realtime_priority); !refused.empty()) {
    std::fprintf(stderr, "lola_sim: warning: %s; normal scheduling\n", refused.c_str());
  }
  if (const std::string not_pinned = realtime::pin_to_cpu(options_.cpu); !not_pinned.empty()) {
    std::fprintf(stderr, "lola_sim: warning: %s; running on any CPU\n", not_pinned.c_str());
  }
  const uint64_t period = static_cast<uint64_t>(options_.period.count());
  const double dt = static_cast<double>(period) * 1e-9;
  uint64_t next = 0;
  std::normal_distribution<double> gauss(0.0, 1.0);

  auto close_client = [&](const std::string& why) {
    if (m.client_fd >= 0) ::close(m.client_fd);
    m.client_fd = -1;
    m.awaiting_reply = false;
    std::lock_guard lock(m.mu);
    m.stats.client_connected = false;
    if (!why.empty()) m.stats.last_reply_error = why;
  };

  // Reads whatever the client sent; applies every complete actuator map.
  auto read_replies = [&]() {
    while (m.client_fd >= 0) {
      m.unpacker.reserve_buffer(4096);
      const ssize_t n = ::recv(m.client_fd, m.unpacker.buffer(), m.unpacker.buffer_capacity(), MSG_DONTWAIT);
      if (n == 0) {
        close_client("");
        return;
      }
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK) close_client(std::string("recv: ") + std::strerror(errno));
        return;
      }
      const uint64_t now = runtime::now_ns();
      m.unpacker.buffer_consumed(static_cast<size_t>(n));
      msgpack::object_handle oh;
      while (true) {
        try {
          if (!m.unpacker.next(oh)) break;
        } catch (const std::exception& e) {
          std::lock_guard lock(m.mu);
          ++m.stats.reply_errors;
          m.stats.last_reply_error = std::string("reply is not msgpack: ") + e.what();
          m.unpacker.reset();
          close_client("");  // LoLA cannot resynchronise a stream either
          return;
        }
        const msgpack::object& o = oh.get();
        std::lock_guard lock(m.mu);
        if (m.awaiting_reply) {
          m.latency_us.push_back(static_cast<uint32_t>(std::min<uint64_t>((now - m.sent_ns) / 1000, 0xffffffffu)));
          m.awaiting_reply = false;
        }
        ++m.stats.replies;
        if (o.type != msgpack::type::MAP) {
          ++m.stats.reply_errors;
          m.stats.last_reply_error = "reply is not a map";
          continue;
        }
        JointState j = m.joints;
        ActuatorState a = m.actuators;
        const std::string err = apply_actuator_map(o, j, a);
        if (!err.empty()) {
          // LoLA ignores a bad actuator map as a whole.
          ++m.stats.reply_errors;
          m.stats.last_reply_error = err;
          continue;
        }
        for (float& s : j.stiffness) s = std::clamp(s, 0.0f, 1.0f);
        m.joints = j;
        a.replies = m.actuators.replies + 1;
        m.actuators = a;
      }
    }
  };

  while (running_) {
    if (m.client_fd < 0) {
      pollfd p{m.listen_fd, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int c = ::accept4(m.listen_fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (c < 0) continue;
      m.client_fd = c;
      m.unpacker.reset();
      m.awaiting_reply = false;
      m.drop = false;
      {
        std::lock_guard lock(m.mu);
        m.stats.client_connected = true;
        ++m.stats.clients_accepted;
      }
      next = runtime::now_ns();
    }

    // Until the frame is due: read replies as they come (their latency is measured on arrival).
    while (running_ && m.client_fd >= 0) {
      const uint64_t now = runtime::now_ns();
      if (now >= next) break;
      pollfd p{m.client_fd, POLLIN, 0};
      const int64_t wait = static_cast<int64_t>(next - now);
      timespec ts{static_cast<time_t>(wait / 1000000000), static_cast<long>(wait % 1000000000)};
      if (::ppoll(&p, 1, &ts, nullptr) > 0) read_replies();
    }
    if (!running_ || m.client_fd < 0) continue;
    sleep_until(next);
    const uint64_t now = runtime::now_ns();

    if (m.drop.exchange(false)) {
      close_client("");
      continue;
    }
    // A reply already in the socket is not missed, even if this thread woke up late.
    if (m.awaiting_reply) read_replies();
    if (m.client_fd < 0) continue;
    if (m.awaiting_reply) {
      std::lock_guard lock(m.mu);
      ++m.stats.missed_replies;
      m.awaiting_reply = false;
    }
    const int64_t stall = m.stall_ns.exchange(0);
    if (stall > 0) {
      m.stall_until = now + static_cast<uint64_t>(stall);
      std::lock_guard lock(m.mu);
      ++m.stats.stalls;
    }
    if (now < m.stall_until) {
      next += period;
      continue;
    }

    // ---- models: joints, currents, temperatures, battery, IMU, FSR, sonar ----
    SensorValues sv;
    JointState j;
    {
      std::lock_guard lock(m.mu);
      j = m.joints;
      double total_current = 0;
      for (size_t i = 0; i < kJointCount; ++i) {
        // First-order servo: the position error shrinks by joint_response * stiffness per cycle.
        const double err = j.commanded_position_rad[i] - j.position_rad[i];
        j.position_rad[i] += static_cast<float>(options_.joint_response * j.stiffness[i] * err);
        // Current: holding torque against gravity grows with stiffness, plus the tracking error.
        const double legs = (i >= LHipYawPitch && i <= RAnkleRoll) ? 1.0 : 0.3;
        const double current = j.stiffness[i] * (0.05 + 0.4 * legs) + 2.0 * j.stiffness[i] * std::fabs(err);
        j.current_a[i] = static_cast<float>(current);
        total_current += current;
        // I^2 R heating, Newton cooling.
        double t = j.temperature_c[i];
        t += options_.heat_c_per_a2s * current * current * dt - options_.cool_per_s * (t - options_.ambient_c) * dt;
        j.temperature_c[i] = static_cast<float>(t);
      }
      m.joints = j;
      m.battery_charge =
          std::max(0.0, m.battery_charge - options_.battery_drain_per_s * dt * (1.0 + total_current / 5.0));
      m.battery_temperature += (0.0005 * total_current - 0.001 * (m.battery_temperature - options_.ambient_c)) * dt;
      sv.battery_charge = static_cast<float>(m.battery_charge);
      sv.battery_current_a = static_cast<float>(-(0.8 + total_current));
      sv.battery_temperature_c = static_cast<float>(m.battery_temperature);
      sv.battery_status = 0.0f;
      sv.sonar_m = sonar_from_obstacles(options_.obstacles, options_.sonar_max_m);
      for (int s = 0; s < 2; ++s) {
        if (!m.actuators.sonar_enable[s]) sv.sonar_m[s] = static_cast<float>(options_.sonar_max_m);
      }
    }
    sv.position_rad = j.position_rad;
    sv.stiffness = j.stiffness;
    sv.temperature_c = j.temperature_c;
    sv.current_a = j.current_a;
    for (size_t i = 0; i < kJointCount; ++i) sv.status[i] = j.temperature_c[i] > 75.0f ? 1 : 0;
    sv.accelerometer_mps2 = {0.0f, 0.0f, static_cast<float>(-kGravity)};
    sv.gyroscope_radps = {0.0f, 0.0f, 0.0f};
    sv.angles_rad = {0.0f, 0.0f};
    sv.fsr_kg.fill(static_cast<float>(kRobotMassKg / 8.0));
    sv.touch.fill(0.0f);
    if (options_.noise > 0) {
      for (auto& a : sv.accelerometer_mps2) a += static_cast<float>(options_.noise * 0.05 * gauss(m.rng));
      for (auto& g : sv.gyroscope_radps) g += static_cast<float>(options_.noise * 0.005 * gauss(m.rng));
      for (auto& p : sv.position_rad) p += static_cast<float>(options_.noise * 0.001 * gauss(m.rng));
    }
    if (world_) world_->update(now, j, sv);

    // ---- encode, in the key order LoLA uses ----
    const int malformed = m.malformed.load();
    const bool bad_map = malformed > 0 && (malformed % 2) == 0;  // alternate the kind of damage
    encode_sensor_frame(m.frame, sv, battery_index(options_.battery_order), bad_map);

    const char* data = m.frame.data();
    size_t size = m.frame.size();
    std::vector<char> garbage;
    bool faulty = false;
    if (malformed > 0) {
      m.malformed.fetch_sub(1);
      faulty = true;
      if (!bad_map) {
        // Not msgpack at all: 0xc1 is the one byte msgpack never uses.
        garbage.assign(kSensorFrameBytes, static_cast<char>(0xc1));
        data = garbage.data();
        size = garbage.size();
      }
    } else if (m.truncated.load() > 0) {
      m.truncated.fetch_sub(1);
      faulty = true;
      size /= 2;
    }

    // The reply clock starts before the write: a SCHED_FIFO client may answer before send()
    // returns here.
    m.sent_ns = runtime::now_ns();
    size_t sent = 0;
    while (sent < size) {
      const ssize_t n = ::send(m.client_fd, data + sent, size - sent, MSG_NOSIGNAL);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) {
          pollfd p{m.client_fd, POLLOUT, 0};
          ::poll(&p, 1, 5);
          continue;
        }
        break;
      }
      sent += static_cast<size_t>(n);
    }
    if (sent < size) {
      close_client("");
      continue;
    }
    m.awaiting_reply = true;
    {
      std::lock_guard lock(m.mu);
      m.sensors = sv;
      if (faulty)
        ++m.stats.faulty_frames_sent;
      else
        ++m.stats.frames_sent;
      if (m.sent_ns > next + period / 2) ++m.stats.late_frames;
    }
    next += period;
    // Behind (this thread woke late: the machine, not LoLA): the frames that are due go out at
    // once, as LoLA's hardware clock would have made them and its socket queued them; skipping
    // them would be frames LoLA lost, which it does not. Fell far behind (the machine stalled for
    // longer than a body disconnect): restart the schedule instead of a burst of stale frames.
    if (const uint64_t t = runtime::now_ns(); t > next + kMaxBacklogFrames * period) next = t + period;
  }
}

}  // namespace naostack::lola_sim
