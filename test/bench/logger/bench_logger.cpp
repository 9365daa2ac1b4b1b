// bench_logger: the logger's real-time side (enqueue p50/p99 while the writer runs), the
// writer's sustained Snappy+write throughput, and a long throttled run at robot rates
// (2 x 30 Hz thumbnails made from frames + every topic at its DESIGN.md §4 rate, writer
// throttled to 5 MB/s): drops must be 0. NAOSTACK_LOGGER_RUN_S sets that run's length
// (default 10 s; the recorded figure is a 600 s run).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "naoPubSubTypes.h"
#include "nao_reflect.hpp"
#include "services/logger/cdr_image.hpp"
#include "services/logger/logger_core.hpp"
#include "services/logger/thumbnail.hpp"
#include "services/runtime/clock.hpp"
#include "services/runtime/params.hpp"

using namespace naostack::logger;
using naostack::runtime::now_ns;
namespace fs = std::filesystem;

namespace {

std::string tmp_file(const char* name)
{
  const auto dir = fs::temp_directory_path() / ("naostack-bench-logger-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}
void cleanup()
{
  fs::remove_all(fs::temp_directory_path() / ("naostack-bench-logger-" + std::to_string(getpid())));
}

// A real sample of type T in CDR: pattern values as tests use, realistic sizes.
template <class T, class PS> std::vector<uint8_t> sample_cdr(uint32_t seed)
{
  T v;
  nao::reflect::fill_pattern(v, seed);
  PS ps;
  eprosima::fastrtps::rtps::SerializedPayload_t p(ps.m_typeSize);
  ps.serialize(&v, &p);
  return std::vector<uint8_t>(p.data, p.data + p.length);
}

void set_percentiles(benchmark::State& state, std::vector<double>& us, const char* p50, const char* p99,
                     const char* max = "max_us")
{
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters[p50] = us[us.size() / 2];
  state.counters[p99] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters[max] = us.back();
}

// config/logger.yaml's options (what the robot runs); each benchmark sets its file and buffer.
LoggerOptions options()
{
  return options_table().read(naostack::runtime::Params::load(naostack::runtime::config_dir() / "logger.yaml"));
}

FileHeader header(size_t topics)
{
  FileHeader h;
  h.robot = "bench";
  for (size_t i = 0; i < topics; ++i) h.topics.push_back({"t" + std::to_string(i), "nao::SensorFrame", "logging"});
  return h;
}

// Enqueue latency of one record of range(0) bytes while the writer thread compresses and writes.
void BM_Enqueue(benchmark::State& state)
{
  LoggerOptions o = options();
  o.file = tmp_file("enqueue.nlog");
  o.buffer_mb = 256;
  LoggerCore core(o, header(1));
  core.start();
  const auto payload = sample_cdr<nao::SensorFrame, nao::SensorFramePubSubType>(1);
  std::vector<uint8_t> data(static_cast<size_t>(state.range(0)));
  for (size_t i = 0; i < data.size(); ++i) data[i] = payload[i % payload.size()];
  std::vector<double> us;
  us.reserve(1 << 21);
  uint64_t dropped = 0, n = 0;
  for (auto _ : state) {
    const uint64_t t0 = now_ns();
    if (!core.log(0, data.data(), static_cast<uint32_t>(data.size()), 0, t0, 0)) dropped++;
    const uint64_t t1 = now_ns();
    if (us.size() < us.capacity()) us.push_back((t1 - t0) * 1e-3);
    // Pace at about 20 kHz so the writer keeps up and the ring never fills.
    if ((++n & 63) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  core.stop();
  set_percentiles(state, us, "p50_us", "p99_us");
  state.counters["missed"] = static_cast<double>(dropped);
  state.counters["record_bytes"] = static_cast<double>(data.size());
  cleanup();
}

// The writer: Snappy blocks of realistic records written to a file, as fast as it goes.
void BM_SustainedSnappyWrite(benchmark::State& state)
{
  // 64 different frames of each (pattern values from different seeds): repeating one sample
  // would let Snappy find whole-record matches and overstate both speed and ratio.
  std::vector<std::vector<uint8_t>> sensor_set, boundary_set;
  for (uint32_t k = 0; k < 64; ++k) {
    sensor_set.push_back(sample_cdr<nao::SensorFrame, nao::SensorFramePubSubType>(100 + k));
    boundary_set.push_back(sample_cdr<nao::FieldBoundary, nao::FieldBoundaryPubSubType>(200 + k));
  }
  uint32_t pick = 0;
  // A thumbnail of a field-like frame (smooth: compresses like real ones).
  std::vector<uint16_t> px(2400);
  for (size_t i = 0; i < px.size(); ++i) px[i] = pack655(90 + (i % 40) / 4, 100, 95 + (i / 40) % 3);
  std::vector<uint8_t> thumb(thumbnail_cdr_bytes(px.size()));
  write_thumbnail_cdr(thumb.data(), thumb.size(), ThumbnailMeta{1, 1, 1, 0, 40, 60}, px.data(), px.size());
  LogFileWriter w(1 << 20, 1 << 20);
  const auto file = tmp_file("sustained.nlog");
  w.open(file, header(3));
  uint64_t raw = 0;
  for (auto _ : state) {
    for (int k = 0; k < 83; ++k) {  // one second of a robot, roughly: 83 sensor frames, 60 thumbnails
      const auto& sensors = sensor_set[pick % 64];
      const auto& boundary = boundary_set[(pick * 7) % 64];
      pick++;
      RecordHeader h;
      h.length = static_cast<uint32_t>(sensors.size());
      h.receive_ns = now_ns();
      w.add(h, sensors.data());
      raw += sensors.size() + kRecordHeaderBytes;
      if (k < 60) {
        h.topic = 1;
        h.length = static_cast<uint32_t>(thumb.size());
        w.add(h, thumb.data());
        h.topic = 2;
        h.length = static_cast<uint32_t>(boundary.size());
        w.add(h, boundary.data());
        raw += thumb.size() + boundary.size() + 2 * kRecordHeaderBytes;
      }
    }
  }
  w.flush();
  state.counters["MBps"] = benchmark::Counter(static_cast<double>(raw) / 1e6, benchmark::Counter::kIsRate);
  state.counters["compression_ratio"] = static_cast<double>(w.raw_bytes()) / static_cast<double>(w.bytes_written());
  w.close();
  cleanup();
}

// The long run: robot rates into the real core, writer throttled to 5 MB/s.
void BM_ThrottledRobotRun(benchmark::State& state)
{
  const char* env = std::getenv("NAOSTACK_LOGGER_RUN_S");
  const double seconds = env ? std::atof(env) : 10.0;
  struct Source {
    uint16_t topic;
    double hz;
    std::vector<uint8_t> cdr;
  };
  std::vector<Source> src = {
      {0, 83, sample_cdr<nao::SensorFrame, nao::SensorFramePubSubType>(1)},
      {1, 83, sample_cdr<nao::JointCommand, nao::JointCommandPubSubType>(2)},
      {2, 83, sample_cdr<nao::Odometry, nao::OdometryPubSubType>(3)},
      {3, 83, sample_cdr<nao::ObstacleModel, nao::ObstacleModelPubSubType>(4)},
      {4, 60, sample_cdr<nao::FieldBoundary, nao::FieldBoundaryPubSubType>(5)},
      {5, 60, sample_cdr<nao::VisualObstacles, nao::VisualObstaclesPubSubType>(6)},
      {6, 10, sample_cdr<nao::UsObstacles, nao::UsObstaclesPubSubType>(7)},
      {7, 10, sample_cdr<nao::LedCommand, nao::LedCommandPubSubType>(8)},
      {8, 1, sample_cdr<nao::RobotHealth, nao::RobotHealthPubSubType>(9)},
      {9, 8, sample_cdr<nao::ServiceStatus, nao::ServiceStatusPubSubType>(10)},
      {10, 1, sample_cdr<nao::HalStatus, nao::HalStatusPubSubType>(11)},
      {11, 2, sample_cdr<nao::GameState, nao::GameStatePubSubType>(12)},
  };
  const uint16_t thumb_topic = 12;
  FileHeader h = header(13);
  LoggerOptions o = options();
  o.file = tmp_file("throttled.nlog");
  o.buffer_mb = 600;    // §4.1
  o.throttle_mbps = 5;  // 5 MB/s
  // Two camera frames that look like the field, with noise (thumbnails vary frame to frame).
  std::vector<std::vector<uint8_t>> frames(8, std::vector<uint8_t>(614400));
  std::mt19937 rng(1);
  for (auto& f : frames) {
    for (size_t i = 0; i < f.size(); i += 4) {
      const int row = static_cast<int>(i / 1280);
      const uint8_t y = static_cast<uint8_t>((row < 100 ? 180 : 90) + rng() % 8);
      f[i] = y;
      f[i + 1] = static_cast<uint8_t>(100 + rng() % 4);
      f[i + 2] = y;
      f[i + 3] = static_cast<uint8_t>(95 + rng() % 4);
    }
  }
  for (auto _ : state) {
    LoggerCore core(o, h);
    core.start();
    Thumbnailer thumbs[2] = {Thumbnailer(640, 480), Thumbnailer(640, 480)};
    std::vector<uint16_t> px(2400);
    std::vector<uint8_t> tcdr(thumbnail_cdr_bytes(2400));
    std::vector<double> enqueue_us, thumb_us;
    enqueue_us.reserve(1 << 22);
    thumb_us.reserve(1 << 20);
    std::vector<uint64_t> next(src.size(), 0);
    uint64_t next_frame = 0, frame_no = 0, offered = 0;
    const uint64_t start = now_ns(), end = start + static_cast<uint64_t>(seconds * 1e9);
    while (now_ns() < end) {
      const uint64_t now = now_ns();
      for (size_t i = 0; i < src.size(); ++i) {
        if (now >= next[i]) {
          next[i] = (next[i] ? next[i] : now) + static_cast<uint64_t>(1e9 / src[i].hz);
          const uint64_t t0 = now_ns();
          core.log(src[i].topic, src[i].cdr.data(), static_cast<uint32_t>(src[i].cdr.size()), 0, t0, 0);
          enqueue_us.push_back((now_ns() - t0) * 1e-3);
          offered++;
        }
      }
      if (now >= next_frame) {  // both cameras at 30 Hz: the logger's camera path
        next_frame = (next_frame ? next_frame : now) + 33'333'333;
        for (uint8_t cam = 0; cam < 2; ++cam) {
          const uint64_t t0 = now_ns();
          thumbs[cam].make(frames[(frame_no + cam) % frames.size()].data(), 1280, px.data());
          write_thumbnail_cdr(tcdr.data(), tcdr.size(),
                              ThumbnailMeta{t0, static_cast<uint32_t>(frame_no), t0, cam, 40, 60}, px.data(),
                              px.size());
          core.log(thumb_topic, tcdr.data(), static_cast<uint32_t>(tcdr.size()), 0, t0, 0);
          thumb_us.push_back((now_ns() - t0) * 1e-3);
          offered++;
        }
        frame_no++;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    core.stop();
    const auto st = core.stats();
    set_percentiles(state, enqueue_us, "enqueue_p50_us", "enqueue_p99_us", "enqueue_max_us");
    set_percentiles(state, thumb_us, "camera_path_p50_us", "camera_path_p99_us", "camera_path_max_us");
    state.counters["missed"] = static_cast<double>(st.dropped);
    state.counters["offered"] = static_cast<double>(offered);
    state.counters["written_MB"] = static_cast<double>(st.bytes_written) / 1e6;
    state.counters["written_MBps"] = static_cast<double>(st.bytes_written) / 1e6 / seconds;
    state.counters["raw_MBps"] = static_cast<double>(st.raw_bytes_written) / 1e6 / seconds;
    state.counters["compression_ratio"] = st.compression_ratio;
    state.counters["seconds"] = seconds;
  }
  cleanup();
}

// What the raw type saves per received sample: the logger's deserialize() is one memcpy of the
// payload into the ring; a typed logger would deserialize into the generated type and serialize
// it again into the ring.
template <class T, class PS> void BM_RawCopy(benchmark::State& state)
{
  auto bytes = sample_cdr<T, PS>(21);
  std::vector<uint8_t> dst(bytes.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), bytes.data(), bytes.size());
    benchmark::DoNotOptimize(dst.data());
  }
  state.counters["MBps"] =
      benchmark::Counter(static_cast<double>(bytes.size()) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
template <class T, class PS> void BM_DeserializeReserialize(benchmark::State& state)
{
  auto bytes = sample_cdr<T, PS>(21);
  PS ps;
  eprosima::fastrtps::rtps::SerializedPayload_t in(ps.m_typeSize), out(ps.m_typeSize);
  std::memcpy(in.data, bytes.data(), bytes.size());
  in.length = static_cast<uint32_t>(bytes.size());
  auto v = std::make_unique<T>();
  for (auto _ : state) {
    ps.deserialize(&in, v.get());
    ps.serialize(v.get(), &out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["MBps"] =
      benchmark::Counter(static_cast<double>(bytes.size()) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_RawCopy, nao::SensorFrame, nao::SensorFramePubSubType);
BENCHMARK_TEMPLATE(BM_DeserializeReserialize, nao::SensorFrame, nao::SensorFramePubSubType);
BENCHMARK_TEMPLATE(BM_RawCopy, nao::FieldBoundary, nao::FieldBoundaryPubSubType);
BENCHMARK_TEMPLATE(BM_DeserializeReserialize, nao::FieldBoundary, nao::FieldBoundaryPubSubType);
BENCHMARK_TEMPLATE(BM_RawCopy, nao::CameraImage, nao::CameraImagePubSubType)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_DeserializeReserialize, nao::CameraImage, nao::CameraImagePubSubType)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Enqueue)->Arg(64)->Arg(900)->Arg(4840)->Unit(benchmark::kMicrosecond)->Iterations(20000);
BENCHMARK(BM_SustainedSnappyWrite)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ThrottledRobotRun)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_MAIN();
