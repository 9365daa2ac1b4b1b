// bench_field_boundary: time per 640x480 image of the §3 detector (target <= 0.5 ms per upper
// image on one core) and of the naive first-green-from-the-top baseline, on sim frames of the
// neighbour_field scenario (rendered once, before timing). Counters: p50_us, p99_us per image.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/params.hpp"
#include "sim/render/render.hpp"

namespace fb = naostack::field_boundary;
namespace geo = naostack::geometry;
namespace sim = naostack::sim;

namespace {

struct Frames {
  struct Frame {
    std::vector<uint8_t> data;
    geo::CameraMatrix cm;
  };
  std::vector<Frame> upper, lower;
  Frames()
  {
    sim::World world(sim::load_scenario(std::string(NAOSTACK_SCENARIO_DIR) + "/neighbour_field.yaml"));
    sim::Renderer r(world);
    sim::WorldState s;
    // 16 instants over the head sweep: the boundary moves, the work per image varies.
    for (int i = 0; i < 16; ++i) {
      world.at(i * 0.5, s);
      for (geo::CameraId cam : {geo::CameraId::Upper, geo::CameraId::Lower}) {
        Frame f;
        f.cm = world.camera_matrix(s, cam);
        f.data.resize(r.frame_bytes());
        r.render(s, f.cm, static_cast<uint64_t>(i * 2 + static_cast<int>(cam)), f.data.data());
        (cam == geo::CameraId::Upper ? upper : lower).push_back(std::move(f));
      }
    }
  }
};

const Frames& frames()
{
  static const Frames f;
  return f;
}

// config/field_boundary.yaml: the detector's parameters and green box the robot runs.
const naostack::runtime::Params& yaml()
{
  static const auto p = naostack::runtime::Params::load(naostack::runtime::config_dir() / "field_boundary.yaml");
  return p;
}
naostack::color::GreenClassifier yaml_green()
{
  return naostack::color::GreenClassifier(naostack::color::read_green_box(yaml(), "green"));
}
fb::FieldBoundaryDetector detector()
{
  return fb::FieldBoundaryDetector(fb::params_table().read(yaml()), yaml_green());
}

template <class Fn> void timed(benchmark::State& state, Fn&& fn)
{
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double q) {
    return us.empty() ? 0.0 : us[std::min(us.size() - 1, static_cast<size_t>(q * us.size()))];
  };
  state.counters["p50_us"] = pct(0.5);
  state.counters["p99_us"] = pct(0.99);
}

void BM_FieldBoundary(benchmark::State& state, geo::CameraId cam)
{
  const auto& fs = cam == geo::CameraId::Upper ? frames().upper : frames().lower;
  fb::FieldBoundaryDetector det = detector();
  size_t i = 0;
  int spots = 0;
  timed(state, [&] {
    const auto& f = fs[i++ % fs.size()];
    const auto& b = det.detect({f.data.data(), 640, 480}, f.cm, cam);
    spots += static_cast<int>(b.spots.size());
    benchmark::DoNotOptimize(b.hull.data());
  });
  state.counters["spots_per_image"] = benchmark::Counter(spots, benchmark::Counter::kAvgIterations);
}

// The baseline the paper replaced (§3): first green run from the top, same scanlines.
void BM_NaiveBaseline(benchmark::State& state, geo::CameraId cam)
{
  const auto& fs = cam == geo::CameraId::Upper ? frames().upper : frames().lower;
  fb::FieldBoundaryDetector det = detector();
  size_t i = 0;
  timed(state, [&] {
    const auto& f = fs[i++ % fs.size()];
    const auto& b = det.detect_naive({f.data.data(), 640, 480}, f.cm, cam);
    benchmark::DoNotOptimize(b.hull.data());
  });
}

// The shared green classifier over a whole image (visual obstacles' sum images use this).
void BM_GreenClassifyImage(benchmark::State& state)
{
  const auto& f = frames().upper.front();
  const naostack::color::GreenClassifier g = yaml_green();
  std::vector<uint8_t> mask(640);
  const naostack::color::YuyvView v(f.data.data(), 640, 480);
  timed(state, [&] {
    for (int r = 0; r < 480; ++r) g.classify_row(v, r, mask.data());
    benchmark::DoNotOptimize(mask.data());
  });
  state.counters["MBps"] =
      benchmark::Counter(614400.0, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

// The field-colour model's update (issue 17, target <= 200 us per image): one estimate from the
// region below the horizon of a rendered lower image. Baseline in the same run: the chroma-box
// calibration it replaced (GreenClassifier::calibrate, same rows).
naostack::color::FieldColorParams field_color_params()
{
  return naostack::color::field_color_table().read(
      naostack::runtime::Params::load(naostack::runtime::config_dir() / "field_color.yaml"));
}

void BM_FieldColorEstimate(benchmark::State& state)
{
  const auto& fs = frames().lower;
  naostack::color::FieldColorEstimator est(field_color_params());
  size_t i = 0;
  int field = 0;
  timed(state, [&] {
    const auto& f = fs[i++ % fs.size()];
    const auto fc =
        est.estimate({f.data.data(), 640, 480}, [&](int x) { return fb::first_row_below_horizon(f.cm, x, 480); });
    field += fc.field;
    benchmark::DoNotOptimize(fc.hue_deg);
  });
  state.counters["field_share"] = benchmark::Counter(field, benchmark::Counter::kAvgIterations);
}

void BM_BoxCalibrationBaseline(benchmark::State& state)
{
  const auto& fs = frames().lower;
  size_t i = 0;
  timed(state, [&] {
    const auto& f = fs[i++ % fs.size()];
    const auto h = geo::horizon_row(f.cm);
    auto g = naostack::color::GreenClassifier::calibrate({f.data.data(), 640, 480}, h ? static_cast<int>(*h) + 1 : 0);
    benchmark::DoNotOptimize(g);
  });
}

// Making a consumer's table from a model (when the rule moved; not per image).
void BM_FieldColorTable(benchmark::State& state)
{
  const auto& f = frames().lower.front();
  naostack::color::FieldColorEstimator est(field_color_params());
  const auto fc = est.estimate({f.data.data(), 640, 480}, [](int) { return 240; });
  timed(state, [&] {
    auto g = naostack::color::classifier_from(fc);
    benchmark::DoNotOptimize(g);
  });
}

}  // namespace

BENCHMARK_CAPTURE(BM_FieldBoundary, upper, geo::CameraId::Upper)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_FieldBoundary, lower, geo::CameraId::Lower)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NaiveBaseline, upper, geo::CameraId::Upper)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NaiveBaseline, lower, geo::CameraId::Lower)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GreenClassifyImage)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FieldColorEstimate)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BoxCalibrationBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FieldColorTable)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
