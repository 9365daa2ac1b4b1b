// bench_sim: time per 640x480 YUYV frame with its ground truth, every scenario and both cameras
// (target <= 10 ms per frame: two cameras at 30 Hz on one core). Frames sweep the scenario's time
// so head motion, walking and obstacles vary. Counters: p50_us, p99_us per frame (wall), cpu_p50_us,
// cpu_p99_us (this thread's CPU time), its render and truth parts, and fps_one_core.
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

// Every scenario of config/scenarios, both cameras: a frame is render() plus ground_truth(), as
// naostack-sim publishes them (cpu_p50_us is the target's figure; render_cpu_p50_us and
// truth_cpu_p50_us its two parts).
void BM_Frame(benchmark::State& state, std::filesystem::path file, geometry::CameraId cam)
{
  sim::World world(sim::load_scenario(file));
  sim::Renderer r(world);
  std::vector<uint8_t> img(r.frame_bytes());
  sim::GroundTruthFrame gt;
  sim::WorldState s;
  std::vector<double> us, cpu, render_cpu, truth_cpu;
  uint64_t frame = 0;
  for (auto _ : state) {
    const double t = std::fmod(static_cast<double>(frame) / 30.0, world.scenario().duration_s);
    world.at(t, s);
    const auto cm = world.camera_matrix(s, cam);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_us();
    r.render(s, cm, frame, img.data());
    const double c1 = thread_cpu_us();
    r.ground_truth(s, cm, gt);
    const double c2 = thread_cpu_us();
    cpu.push_back(c2 - c0);
    render_cpu.push_back(c1 - c0);
    truth_cpu.push_back(c2 - c1);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(img.data());
    benchmark::DoNotOptimize(gt.boundary_row.data());
    ++frame;
  }
  report(state, us, cpu);
  state.counters["render_cpu_p50_us"] = pct(render_cpu, 0.5);
  state.counters["truth_cpu_p50_us"] = pct(truth_cpu, 0.5);
}
}  // namespace

int main(int argc, char** argv)
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  const std::filesystem::path dir = std::filesystem::path(c ? c : NAOSTACK_SOURCE_CONFIG) / "scenarios";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files)
    for (auto [cam, name] :
         {std::pair{geometry::CameraId::Upper, "upper"}, std::pair{geometry::CameraId::Lower, "lower"}})
      benchmark::RegisterBenchmark(("frame/" + f.stem().string() + "/" + name).c_str(), BM_Frame, f, cam)
          ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
