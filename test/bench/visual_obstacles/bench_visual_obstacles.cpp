// bench_visual_obstacles: time per 640x480 frame of the §2.2 detector (target <= 1 ms on one
// core) on rendered sim frames (sim/world + sim/render): an empty field, a crowded field and
// robots close enough to span both cameras. Baseline: the initial detection's cross counts
// without the per-row sum image (every pixel of every cross classified on its own).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "services/runtime/params.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"
#include "sim/render/render.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
namespace sim = naostack::sim;
using naostack::color::GreenClassifier;
using naostack::color::YuyvView;

namespace {

struct Frames {
  struct F {
    std::vector<uint8_t> img;
    geo::CameraMatrix cm;
    int camera;
    geo::Pose2 odo;
  };
  std::vector<F> frames;
};

std::filesystem::path scenario(const std::string& name)
{
  return std::filesystem::path(NAOSTACK_SOURCE_DIR) / "config" / "scenarios" / (name + ".yaml");
}

// The detector's parameters and green box as the robot runs them (config/visual_obstacles.yaml).
const naostack::runtime::Params& yaml()
{
  static const auto p = naostack::runtime::Params::load(naostack::runtime::config_dir() / "visual_obstacles.yaml");
  return p;
}
const vo::Params& params()
{
  static const vo::Params p = vo::params_table().read(yaml());
  return p;
}
const GreenClassifier& green()
{
  static const GreenClassifier g(naostack::color::read_green_box(yaml(), "green"));
  return g;
}

// Lower and upper images of a scenario, every 0.5 s.
const Frames& frames(const std::string& name)
{
  static std::map<std::string, Frames> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Frames& out = cache[name];
  sim::World world(sim::load_scenario(scenario(name)));
  sim::Renderer r(world);
  sim::WorldState s;
  for (double t = 0; t < std::min(10.0, world.scenario().duration_s); t += 0.5) {
    world.at(t, s);
    for (int cam : {1, 0}) {
      Frames::F f;
      f.camera = cam;
      f.cm = world.camera_matrix(s, cam == 0 ? geo::CameraId::Upper : geo::CameraId::Lower);
      f.img.resize(r.frame_bytes());
      r.render(s, f.cm, static_cast<uint64_t>(t * 60) + static_cast<uint64_t>(cam), f.img.data());
      f.odo = s.robot;
      out.frames.push_back(std::move(f));
    }
  }
  return out;
}

void report(benchmark::State& state, std::vector<double>& us)
{
  std::sort(us.begin(), us.end());
  auto pct = [&](double q) {
    return us.empty() ? 0.0 : us[std::min(us.size() - 1, static_cast<size_t>(q * (us.size() - 1) + 0.5))];
  };
  state.counters["p50_us"] = pct(0.5);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = pct(1.0);
}

void BM_Detector(benchmark::State& state, const std::string& name, int camera)
{
  const Frames& fs = frames(name);
  vo::Detector det(params(), green());
  std::vector<double> us;
  us.reserve(100000);
  size_t i = 0;
  uint64_t stamp = 1'000'000'000;
  int obstacles = 0;
  double classified = 0;
  for (auto _ : state) {
    const Frames::F* f;
    do {
      f = &fs.frames[i++ % fs.frames.size()];
    } while (camera >= 0 && f->camera != camera);
    stamp += 16'666'667;
    const auto t0 = std::chrono::steady_clock::now();
    const vo::Result& r = det.process(YuyvView(f->img.data(), 640, 480), f->cm, f->camera, {}, f->odo, stamp);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.obstacles.data());
    obstacles += static_cast<int>(r.obstacles.size());
    classified += static_cast<double>(r.stats.classified_pixels);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, us);
  state.counters["obstacles_per_frame"] = benchmark::Counter(obstacles, benchmark::Counter::kAvgIterations);
  state.counters["classified_px_per_frame"] = benchmark::Counter(classified, benchmark::Counter::kAvgIterations);
}

// The image-space path (process_image_space, for images without a trusted pose) on the same
// frames, the field boundary at the horizon (clipped to the image): every row below it scanned.
void BM_ImageSpace(benchmark::State& state, const std::string& name, int camera)
{
  const Frames& fs = frames(name);
  vo::Detector det(params(), green());
  std::vector<double> us;
  us.reserve(100000);
  std::vector<std::vector<float>> boundaries;
  for (const auto& f : fs.frames) {
    const auto hz = geo::horizon_row(f.cm);
    boundaries.emplace_back(640, std::max(0.0f, hz ? static_cast<float>(*hz) : 0.0f));
  }
  size_t i = 0;
  int obstacles = 0;
  for (auto _ : state) {
    size_t k;
    do {
      k = i++ % fs.frames.size();
    } while (camera >= 0 && fs.frames[k].camera != camera);
    const Frames::F& f = fs.frames[k];
    const auto t0 = std::chrono::steady_clock::now();
    const vo::Result& r = det.process_image_space(YuyvView(f.img.data(), 640, 480), f.camera, boundaries[k]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.obstacles.data());
    obstacles += static_cast<int>(r.obstacles.size());
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, us);
  state.counters["obstacles_per_frame"] = benchmark::Counter(obstacles, benchmark::Counter::kAvgIterations);
}

// Baseline: the same grid and crosses, each pixel of each cross classified on its own.
void BM_NaiveCrossCounts(benchmark::State& state, const std::string& name, int camera)
{
  const Frames& fs = frames(name);
  const GreenClassifier& g = green();
  const vo::Params& p = params();
  std::vector<vo::GridRow> rows;
  rows.reserve(512);
  std::vector<double> us;
  us.reserve(100000);
  size_t i = 0;
  long spots = 0;
  double classified = 0;
  for (auto _ : state) {
    const Frames::F* f;
    do {
      f = &fs.frames[i++ % fs.frames.size()];
    } while (camera >= 0 && f->camera != camera);
    const YuyvView img(f->img.data(), 640, 480);
    const auto t0 = std::chrono::steady_clock::now();
    vo::grid_rows(f->cm, p, rows);
    for (const auto& row : rows)
      for (int x = p.column_spacing_px / 2; x < 640; x += p.column_spacing_px) {
        int hn = 0, ht = 0, vn = 0, vt = 0;
        for (int u = std::max(0, x - row.nh); u <= std::min(639, x + row.nh); ++u, ++ht)
          hn += !g.is_green(img, u, row.y);
        for (int v = std::max(0, row.y - row.n); v <= std::min(479, row.y + row.n); ++v)
          if (v != row.y) vn += !g.is_green(img, x, v), ++vt;
        classified += ht + vt;
        spots += hn > p.non_green_share * ht && vn > p.non_green_share * vt;
      }
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(spots);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, us);
  state.counters["classified_px_per_frame"] = benchmark::Counter(classified, benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_Detector, empty_field_upper, std::string("empty_field"), 0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detector, empty_field_lower, std::string("empty_field"), 1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detector, crowded_field_upper, std::string("crowded_field"), 0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detector, crowded_field_lower, std::string("crowded_field"), 1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detector, close_obstacles_both, std::string("close_obstacles"), -1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ImageSpace, image_space_empty_field_upper, std::string("empty_field"), 0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ImageSpace, image_space_crowded_field_upper, std::string("crowded_field"), 0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ImageSpace, image_space_close_obstacles_both, std::string("close_obstacles"), -1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NaiveCrossCounts, crowded_field_upper_baseline, std::string("crowded_field"), 0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NaiveCrossCounts, close_obstacles_both_baseline, std::string("close_obstacles"), -1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
