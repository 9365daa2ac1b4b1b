// bench_thumbnail: a 640x480 YUYV frame to its 40x60 6/5/5 thumbnail (paper §4.2).
// Baseline in the same binary: the frame split into planes, cv::resize INTER_AREA of Y1, Cb,
// Cr down to 40x60, then the same packing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "services/logger/thumbnail.hpp"

using namespace naostack::logger;

namespace {

std::vector<uint8_t> frame()
{
  std::vector<uint8_t> f(640 * 480 * 2);
  std::mt19937 rng(5);
  for (auto& b : f) b = static_cast<uint8_t>(rng());
  return f;
}

void percentiles(benchmark::State& state, std::vector<double>& us)
{
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["out_bytes"] = 4800;
}

template <class F> void timed(benchmark::State& state, F&& fn)
{
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  percentiles(state, us);
}

void BM_Thumbnail(benchmark::State& state, ThumbnailImpl impl)
{
#if defined(__x86_64__)
  if (impl == ThumbnailImpl::avx2 && !__builtin_cpu_supports("avx2")) {
    state.SkipWithError("no AVX2 on this CPU");
    return;
  }
#endif
  const auto f = frame();
  Thumbnailer t(640, 480, 8, 8, impl);
  std::vector<uint16_t> out(t.pixels());
  timed(state, [&] {
    t.make(f.data(), 1280, out.data());
    benchmark::DoNotOptimize(out.data());
  });
}

void BM_ThumbnailReference(benchmark::State& state)
{
  const auto f = frame();
  std::vector<uint16_t> out(2400);
  timed(state, [&] {
    thumbnail_reference(f.data(), 1280, 640, 480, 8, 8, out.data());
    benchmark::DoNotOptimize(out.data());
  });
}

void BM_OpenCvInterAreaBaseline(benchmark::State& state)
{
  auto f = frame();
  std::vector<uint16_t> out(2400);
  cv::Mat planes[4], small[4];
  timed(state, [&] {
    const cv::Mat yuyv(480, 320, CV_8UC4, f.data());  // one element per macro-pixel
    cv::split(yuyv, planes);
    for (int c : {0, 1, 3}) cv::resize(planes[c], small[c], cv::Size(40, 60), 0, 0, cv::INTER_AREA);
    for (int y = 0; y < 60; ++y) {
      for (int x = 0; x < 40; ++x) {
        out[y * 40 + x] = pack655(small[0].at<uint8_t>(y, x), small[1].at<uint8_t>(y, x), small[3].at<uint8_t>(y, x));
      }
    }
    benchmark::DoNotOptimize(out.data());
  });
}

}  // namespace

BENCHMARK_CAPTURE(BM_Thumbnail, avx2, ThumbnailImpl::avx2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Thumbnail, sse2, ThumbnailImpl::sse2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Thumbnail, portable, ThumbnailImpl::portable)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThumbnailReference)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvInterAreaBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
