// bench_sim: render time per 640x480 YUYV frame for both cameras (target <= 10 ms per frame,
// two cameras at 30 Hz on one core), and the ground truth per frame. Frames sweep the scenario's
// time so head motion, walking and obstacles vary. Counters: p50_us, p99_us per frame, and
// fps_one_core (frames per second one core renders at that median).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "sim/render/render.hpp"

using namespace naostack;

namespace {
std::filesystem::path scenario_path(const char* name)
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  std::filesystem::path dir = c ? c : NAOSTACK_SOURCE_CONFIG;
  return dir / "scenarios" / (std::string(name) + ".yaml");
}

double thread_cpu_us()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) / 1e3;
}

double pct(std::vector<double>& v, double q)
{
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(static_cast<double>(v.size()) * q))];
}

// Wall-clock percentiles (p50_us, p99_us) and this thread's CPU time per frame (cpu_p50_us,
// cpu_p99_us): on a shared machine the CPU time is what one core spends on a frame.
void report(benchmark::State& state, std::vector<double>& us, std::vector<double>& cpu)
{
  state.counters["p50_us"] = pct(us, 0.5);
  state.counters["p99_us"] = pct(us, 0.99);
  const double c50 = pct(cpu, 0.5);
  state.counters["cpu_p50_us"] = c50;
  state.counters["cpu_p99_us"] = pct(cpu, 0.99);
  state.counters["fps_one_core"] = 1e6 / c50;
}

void BM_Render(benchmark::State& state, const char* scenario, geometry::CameraId cam)
{
  sim::World world(sim::load_scenario(scenario_path(scenario)));
  sim::Renderer r(world);
  std::vector<uint8_t> img(r.frame_bytes());
  sim::WorldState s;
  std::vector<double> us, cpu;
  uint64_t frame = 0;
  for (auto _ : state) {
    const double t = std::fmod(static_cast<double>(frame) / 30.0, world.scenario().duration_s);
    world.at(t, s);
    const auto cm = world.camera_matrix(s, cam);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_us();
    r.render(s, cm, frame, img.data());
    cpu.push_back(thread_cpu_us() - c0);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(img.data());
    ++frame;
  }
  report(state, us, cpu);
}

void BM_GroundTruth(benchmark::State& state, const char* scenario, geometry::CameraId cam)
{
  sim::World world(sim::load_scenario(scenario_path(scenario)));
  sim::Renderer r(world);
  sim::GroundTruthFrame gt;
  sim::WorldState s;
  std::vector<double> us, cpu;
  uint64_t frame = 0;
  for (auto _ : state) {
    world.at(static_cast<double>(frame) / 30.0, s);
    const auto cm = world.camera_matrix(s, cam);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_us();
    r.ground_truth(s, cm, gt);
    cpu.push_back(thread_cpu_us() - c0);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(gt.boundary_row.data());
    ++frame;
  }
  report(state, us, cpu);
}
}  // namespace

BENCHMARK_CAPTURE(BM_Render, empty_upper, "empty_field", geometry::CameraId::Upper)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, empty_lower, "empty_field", geometry::CameraId::Lower)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, crowded_upper, "crowded_field", geometry::CameraId::Upper)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, crowded_lower, "crowded_field", geometry::CameraId::Lower)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, close_upper, "close_obstacles", geometry::CameraId::Upper)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, close_lower, "close_obstacles", geometry::CameraId::Lower)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, walk_blur_upper, "walk_past_obstacles", geometry::CameraId::Upper)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, neighbour_upper, "neighbour_field", geometry::CameraId::Upper)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GroundTruth, crowded_upper, "crowded_field", geometry::CameraId::Upper)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
