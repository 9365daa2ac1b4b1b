// bench_foxglove: what the Foxglove bridge (naostack-foxglove, a process of its own) costs, with
// two simulated robots publishing every perception topic at the rates of DESIGN.md §4 from this
// process (each robot a participant in its own partition, loopback profile):
//   sensors, odometry, obstacle model, us obstacles 83 Hz; both cameras 30 Hz (614,400 B each);
//   field boundary and visual obstacles 60 Hz (per image); thumbnails 10 Hz; health 1 Hz.
// Latency/0  baseline: robot0's nao/odometry, publish -> a plain DDS reader in this process
// Latency/1  the same samples, publish -> the Message Data frame at a WebSocket client of the
//            bridge (a Boost.Beast client here). Both stamp CLOCK_MONOTONIC, shared by the processes.
//            Counters p50_us, p99_us, samples.
// BridgeCpu/0  baseline: the bridge with no client (DDS discovery and reading only)
// BridgeCpu/1  one client subscribed to every cdr channel of both robots
// BridgeCpu/2  ... and to every foxglove.* channel (images, annotations, scenes as JSON)
//            Counters cpu_pct (the bridge process's user + system time over wall time, 100 = one
//            core), rx_MBps, rx_frames_per_s and rx_foxglove_frames_per_s (json) at the client, 5 s.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>  // before Boost 1.74 asio (std::exchange)
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "nao.h"
#include "services/runtime/clock.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"
#include "test/support/process.hpp"

extern char** environ;

using namespace naostack;
namespace fdds = eprosima::fastdds::dds;
namespace net = boost::asio;
namespace websocket = boost::beast::websocket;
using tcp = net::ip::tcp;
using nlohmann::json;

namespace {

int domain()
{
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  return d && *d ? std::atoi(d) : 23;
}

// ---- two robots at full rate -----------------------------------------------------------------
class Robot {
public:
  explicit Robot(const std::string& name)
  {
    runtime::ParticipantOptions o;
    o.domain = domain();
    o.robot = name;
    o.name = "bench-" + name;
    p_ = std::make_unique<runtime::Participant>(o);
    image_ = std::make_unique<nao::CameraImage>();
    image_->width(640);
    image_->height(480);
    for (size_t i = 0; i < image_->data().size(); ++i) image_->data()[i] = static_cast<uint8_t>(i * 7);
    for (int i = 0; i < 17; ++i) {
      nao::Point2 q;
      q.x(static_cast<float>(i * 40));
      q.y(static_cast<float>(200 + (i % 3) * 5));
      boundary_.hull_image().push_back(q);
      boundary_.spots_image().push_back(q);
    }
    boundary_.valid(true);
    nao::VisualObstacle vo;
    vo.width_m(0.4f);
    vo.height_m(0.6f);
    obstacles_.obstacles().push_back(vo);
    nao::TrackedObstacle to;
    to.position_m().x(1.f);
    model_.obstacles().push_back(to);
    thumb_.width(40);
    thumb_.height(60);
    thumb_.pixels().resize(2400, 0x8210);
    health_.robot_name(name);
    thread_ = std::thread([this] { run(); });
  }
  ~Robot()
  {
    stop_ = true;
    thread_.join();
  }

private:
  template <class T> fdds::DataWriter* writer(const topics::Topic<T>& t)
  {
    return p_->create_writer(t.name, t.type_name, t.profile);
  }
  template <class T> void put(fdds::DataWriter* w, T& s, uint32_t seq)
  {
    s.header().stamp_ns(runtime::now_ns());
    s.header().seq(seq);
    w->write(&s);
  }
  void run()
  {
    auto* sensors = writer(topics::sensors);
    auto* odometry = writer(topics::odometry);
    auto* up = writer(topics::camera_upper);
    auto* low = writer(topics::camera_lower);
    auto* boundary = writer(topics::field_boundary);
    auto* visual = writer(topics::visual_obstacles);
    auto* us = writer(topics::us_obstacles);
    auto* model = writer(topics::obstacle_model);
    auto* thumb = writer(topics::thumbnail);
    auto* health = writer(topics::health);
    nao::SensorFrame sf;
    nao::Odometry od;
    nao::UsObstacles uo;
    const auto t0 = std::chrono::steady_clock::now();
    for (uint32_t tick = 0; !stop_; ++tick) {  // a 12 ms LoLA cycle; images every 33 ms
      std::this_thread::sleep_until(t0 + tick * std::chrono::microseconds(12000));
      put(sensors, sf, tick);
      put(odometry, od, tick);
      put(us, uo, tick);
      put(model, model_, tick);
      const uint32_t frames = static_cast<uint32_t>(tick * 12 / 33.3);
      if (frames != last_frame_) {
        last_frame_ = frames;
        image_->camera(0);
        put(up, *image_, frames);
        image_->camera(1);
        put(low, *image_, frames);
        for (uint8_t cam = 0; cam < 2; ++cam) {
          boundary_.camera(cam);
          put(boundary, boundary_, frames * 2 + cam);
          obstacles_.camera(cam);
          put(visual, obstacles_, frames * 2 + cam);
        }
        if (frames % 3 == 0) {
          thumb_.camera(static_cast<uint8_t>(frames % 2));
          put(thumb, thumb_, frames / 3);
        }
      }
      if (tick % 83 == 0) put(health, health_, tick / 83);
    }
  }
  std::unique_ptr<runtime::Participant> p_;
  std::unique_ptr<nao::CameraImage> image_;
  nao::FieldBoundary boundary_;
  nao::VisualObstacles obstacles_;
  nao::ObstacleModel model_;
  nao::Thumbnail thumb_;
  nao::RobotHealth health_;
  uint32_t last_frame_ = UINT32_MAX;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct Robots {
  Robot a{"robot0"}, b{"robot1"};
};
Robots& robots()
{
  static Robots r;
  return r;
}

// ---- the bridge process ------------------------------------------------------------------------
class Bridge {
public:
  Bridge()
  {
    const auto exe = std::filesystem::read_symlink("/proc/self/exe").parent_path() / "naostack-foxglove";
    port_ = 20000 + static_cast<int>(getpid() % 20000);
    const std::string port = std::to_string(port_), dom = std::to_string(domain());
    std::vector<std::string> args{exe.string(), "--port", port, "--domain", dom};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // Its stdout (the "listening" line, its counters) stays out of this binary's JSON.
    posix_spawn_file_actions_t io;
    posix_spawn_file_actions_init(&io);
    posix_spawn_file_actions_addopen(&io, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int rc = posix_spawn(&pid_, argv[0], &io, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&io);
    if (rc != 0) throw std::runtime_error("cannot start " + exe.string());
    std::this_thread::sleep_for(std::chrono::seconds(3));  // listening, robots discovered
  }
  ~Bridge()
  {
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
  }
  int port() const { return port_; }
  // user + system CPU seconds so far.
  double cpu_s() const { return naostack::test::cpu_seconds(pid_); }

private:
  pid_t pid_ = -1;
  int port_ = 0;
};

// ---- a WebSocket client of the bridge ----------------------------------------------------------
class Client {
public:
  explicit Client(int port)
  {
    ws_.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<uint16_t>(port)));
    ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
      r.set(boost::beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws_.handshake("127.0.0.1", "/");
    thread_ = std::thread([this] { run(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // advertisements
  }
  ~Client()
  {
    stop_ = true;
    boost::system::error_code ec;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ec);
    thread_.join();
  }
  // Subscribes to the channels whose topic the predicate accepts; returns how many.
  template <class F> int subscribe(F accept)
  {
    json subs = json::array();
    {
      std::lock_guard lock(mu_);
      for (const auto& [topic, ch] : channels_) {
        if (!accept(topic, ch.second)) continue;
        subs.push_back({{"id", ch.first}, {"channelId", ch.first}});
        topic_of_[ch.first] = topic;
      }
    }
    const std::string m = json{{"op", "subscribe"}, {"subscriptions", subs}}.dump();
    std::lock_guard lock(write_mu_);
    ws_.text(true);
    ws_.write(net::buffer(m));
    return static_cast<int>(subs.size());
  }
  std::atomic<uint64_t> bytes{0}, frames{0}, json_frames{0};
  std::mutex lat_mu;
  std::vector<double> latency_us;  // odometry of robot0
  std::atomic<bool> measure{false};

private:
  void run()
  {
    boost::beast::flat_buffer buf;
    while (!stop_) {
      boost::system::error_code ec;
      ws_.read(buf, ec);
      if (ec) return;
      const auto d = buf.data();
      const auto* p = static_cast<const uint8_t*>(d.data());
      if (ws_.got_text()) {
        const json m = json::parse(std::string(reinterpret_cast<const char*>(p), d.size()), nullptr, false);
        if (m.is_object() && m.value("op", "") == "advertise") {
          std::lock_guard lock(mu_);
          for (const auto& c : m["channels"]) channels_[c["topic"]] = {c["id"].get<uint32_t>(), c["encoding"]};
        }
      } else if (d.size() >= 13 && p[0] == 1) {
        const uint64_t now = runtime::now_ns();
        bytes += d.size();
        frames++;
        uint32_t sub = 0;
        std::memcpy(&sub, p + 1, 4);
        bool odo = false;
        {
          std::lock_guard lock(mu_);
          auto it = topic_of_.find(sub);
          odo = it != topic_of_.end() && it->second == "robot0/nao/odometry";
          if (it != topic_of_.end() && channels_[it->second].second == "json") json_frames++;
        }
        if (odo && measure && d.size() >= 13 + 4 + 8) {
          uint64_t stamp = 0;
          std::memcpy(&stamp, p + 13 + 4, 8);  // CDR: encapsulation, then the header's stamp_ns
          std::lock_guard lock(lat_mu);
          latency_us.push_back(static_cast<double>(now - stamp) * 1e-3);
        }
      }
      buf.consume(buf.size());
    }
  }
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_{ioc_};
  std::mutex mu_, write_mu_;
  std::map<std::string, std::pair<uint32_t, std::string>> channels_;  // topic -> id, encoding
  std::map<uint32_t, std::string> topic_of_;                          // subscription -> topic
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The baseline reader: robot0's odometry straight from DDS.
class OdometryReader : public fdds::DataReaderListener {
public:
  OdometryReader()
  {
    runtime::ParticipantOptions o;
    o.domain = domain();
    o.robot = "bench-reader";
    o.name = "bench-odometry-reader";
    p_ = std::make_unique<runtime::Participant>(o);
    reader_ =
        p_->create_reader(topics::odometry.name, topics::odometry.type_name, topics::odometry.profile, this, "robot0");
  }
  ~OdometryReader() { p_->destroy(reader_); }
  void on_data_available(fdds::DataReader* r) override
  {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || !measure) continue;
      const uint64_t now = runtime::now_ns();
      std::lock_guard lock(mu);
      latency_us.push_back(static_cast<double>(now - sample_.header().stamp_ns()) * 1e-3);
    }
  }
  std::atomic<bool> measure{false};
  std::mutex mu;
  std::vector<double> latency_us;

private:
  std::unique_ptr<runtime::Participant> p_;
  fdds::DataReader* reader_ = nullptr;
  nao::Odometry sample_;
};

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

void latency(benchmark::State& state)
{
  robots();
  const bool bridge = state.range(0) == 1;
  std::vector<double> lat;
  for (auto _ : state) {
    if (!bridge) {
      OdometryReader r;
      std::this_thread::sleep_for(std::chrono::seconds(2));  // matched
      r.measure = true;
      std::this_thread::sleep_for(std::chrono::seconds(5));
      r.measure = false;
      std::lock_guard lock(r.mu);
      lat = r.latency_us;
    } else {
      Bridge b;
      Client c(b.port());
      c.subscribe([](const std::string& t, const std::string&) { return t == "robot0/nao/odometry"; });
      std::this_thread::sleep_for(std::chrono::seconds(1));
      c.measure = true;
      std::this_thread::sleep_for(std::chrono::seconds(5));
      c.measure = false;
      std::lock_guard lock(c.lat_mu);
      lat = c.latency_us;
    }
  }
  state.counters["p50_us"] = percentile(lat, 0.5);
  state.counters["p99_us"] = percentile(lat, 0.99);
  state.counters["samples"] = static_cast<double>(lat.size());
  state.SetLabel(bridge ? "publish -> WebSocket frame via naostack-foxglove" : "publish -> DDS reader (baseline)");
}

void bridge_cpu(benchmark::State& state)
{
  robots();
  const int mode = static_cast<int>(state.range(0));
  double cpu_pct = 0, mbps = 0, fps = 0, json_fps = 0;
  int subscribed = 0;
  for (auto _ : state) {
    Bridge b;
    std::unique_ptr<Client> c;
    if (mode > 0) {
      c = std::make_unique<Client>(b.port());
      subscribed = c->subscribe([mode](const std::string&, const std::string& encoding) {
        return encoding == "cdr" || (mode == 2 && encoding == "json");
      });
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const double cpu0 = b.cpu_s();
    const uint64_t bytes0 = c ? c->bytes.load() : 0, frames0 = c ? c->frames.load() : 0;
    const uint64_t json0 = c ? c->json_frames.load() : 0;
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::seconds(5));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_pct = 100 * (b.cpu_s() - cpu0) / wall;
    if (c) {
      mbps = static_cast<double>(c->bytes - bytes0) / wall / 1e6;
      fps = static_cast<double>(c->frames - frames0) / wall;
      json_fps = static_cast<double>(c->json_frames - json0) / wall;
    }
  }
  state.counters["cpu_pct"] = cpu_pct;
  state.counters["rx_MBps"] = mbps;
  state.counters["rx_frames_per_s"] = fps;
  state.counters["rx_foxglove_frames_per_s"] = json_fps;
  state.counters["channels"] = subscribed;
  const char* what[] = {"no client (baseline)", "every cdr channel", "every cdr + foxglove.* channel"};
  state.SetLabel(what[mode]);
}

}  // namespace

BENCHMARK(latency)->Name("Latency")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(bridge_cpu)->Name("BridgeCpu")->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
