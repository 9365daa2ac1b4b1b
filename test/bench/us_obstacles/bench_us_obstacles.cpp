// bench_us_obstacles: time to enter one sonar frame into the grid and cluster it (paper §2.1),
// target <= 20 us per frame. Percentiles from a per-iteration clock; the whole update (forget
// check, both cones, clustering) is what the node's handler spends per sonar frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "services/us_obstacles/us_obstacles.hpp"
#include "test/support/params.hpp"

namespace us = naostack::us_obstacles;

namespace {

// config/us_obstacles.yaml, as the robot runs it.
us::Config v6_config()
{
  return naostack::test::service_params(us::config_table(), "us_obstacles");
}

void report(benchmark::State& state, std::vector<double>& us_times)
{
  std::sort(us_times.begin(), us_times.end());
  if (us_times.empty()) return;
  auto pct = [&](double p) {
    return us_times[std::min(us_times.size() - 1, static_cast<size_t>(p * us_times.size()))];
  };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us_times.back();
  state.counters["missed"] =
      static_cast<double>(std::count_if(us_times.begin(), us_times.end(), [](double t) { return t > 20.0; }));
}

// A robot walking at 0.2 m/s and turning, a NAO-sized obstacle ahead-left: the two LoLA cones
// (left-to-left, right-to-right) with one echo each, the grid shifting under the robot.
template <class Echoes> void run(benchmark::State& state, int pairs, Echoes echoes)
{
  us::UsObstacleModel model(v6_config());
  std::vector<double> times;
  times.reserve(1 << 20);
  std::array<us::Measurement, 4> m{};
  uint64_t i = 0;
  for (auto _ : state) {
    const double t = static_cast<double>(i) * 0.096;
    const us::Pose2 pose{0.2 * std::fmod(t, 10.0), 0.05 * std::sin(t), 0.3 * std::sin(0.5 * t)};
    for (int p = 0; p < pairs; ++p) {
      m[p].pair = static_cast<us::Pair>(p);
      echoes(m[p], i, p);
    }
    const auto t0 = std::chrono::steady_clock::now();
    model.set_odometry(pose);
    auto obs = model.update(static_cast<uint64_t>(t * 1e9), std::span(m.data(), static_cast<size_t>(pairs)));
    benchmark::DoNotOptimize(obs.data());
    const auto t1 = std::chrono::steady_clock::now();
    if (times.size() < times.capacity()) times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++i;
  }
  report(state, times);
}

void BM_UpdateTwoConesObstacle(benchmark::State& state)
{
  run(state, 2, [](us::Measurement& m, uint64_t i, int p) {
    m.echo_count = 1;
    m.echoes_m[0] = static_cast<float>(0.55 + 0.01 * std::sin(0.7 * static_cast<double>(i) + p));
  });
}
BENCHMARK(BM_UpdateTwoConesObstacle);

void BM_UpdateTwoConesEmptyField(benchmark::State& state)
{
  run(state, 2, [](us::Measurement& m, uint64_t, int) {
    m.echo_count = 1;
    m.echoes_m[0] = 5.0f;  // no echo: the whole cone up to 1.2 m is freed
  });
}
BENCHMARK(BM_UpdateTwoConesEmptyField);

// The paper's NAO V4 worst case: all four pairs, ten echoes each.
void BM_UpdateFourPairsTenEchoes(benchmark::State& state)
{
  run(state, 4, [](us::Measurement& m, uint64_t i, int p) {
    m.echo_count = 10;
    for (int e = 0; e < 10; ++e) {
      m.echoes_m[e] = static_cast<float>(0.3 + 0.09 * e + 0.005 * std::sin(static_cast<double>(i) + p));
    }
  });
}
BENCHMARK(BM_UpdateFourPairsTenEchoes);

// Clustering alone on a grid with several obstacles (its share of the update).
void BM_ClusterOnly(benchmark::State& state)
{
  us::UsGrid g(v6_config());
  g.move_to({0, 0, 0});
  for (int k = 0; k < 16; ++k) {
    for (int y = -30; y < 30; y += 12) {
      for (int x = -30; x < 30; x += 12) {
        for (int dy = 0; dy < 3; ++dy)
          for (int dx = 0; dx < 6; ++dx) g.push(x + dx, y + dy, true);
      }
    }
  }
  std::vector<double> times;
  times.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto obs = g.cluster();
    benchmark::DoNotOptimize(obs.data());
    const auto t1 = std::chrono::steady_clock::now();
    if (times.size() < times.capacity()) times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, times);
}
BENCHMARK(BM_ClusterOnly);

}  // namespace

BENCHMARK_MAIN();
