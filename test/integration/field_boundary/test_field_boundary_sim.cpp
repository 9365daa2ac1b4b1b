// Acceptance over DDS with the sim process (issue 6): naostack-sim publishes both cameras at
// 30 Hz (neighbouring field scenario, its goals beyond the gap); the field_boundary node answers
// every image the probe saw with a nao/field_boundary of the same stamp and camera, and the upper
// boundaries follow the sim's ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>
#include <thread>

#include "services/field_boundary/node.hpp"
#include "services/runtime/host.hpp"
#include "test/integration/field_boundary/probe.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

runtime::HostOptions options(const std::string& node)
{
  return fbtest::host_options("fbsim", node);
}

}  // namespace

TEST(FieldBoundarySim, EverySimImageGetsABoundary)
{
  const auto reg = fbtest::registry();
  runtime::Host node_host(reg, options("field_boundary"));
  runtime::Host probe_host(reg, options("fb_probe"));
  auto& probe = dynamic_cast<fbtest::Probe&>(probe_host.node(0));
  probe.watch_sim();

  test::Process sim({test::bin("naostack-sim"), "--scenario", "neighbour_field", "--no-lola", "--domain",
                     std::to_string(test::domain()), "--robot", "fbsim"});
  // Let discovery settle, then count a 4 s window.
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return probe.images.size() > 10 && probe.boundaries.size() > 10;
      },
      30s))
      << "sim stderr: " << sim.err();
  uint64_t window_start = 0;
  {
    std::lock_guard lock(probe.mu);
    window_start = probe.images.back().first;
  }
  std::this_thread::sleep_for(4s);
  uint64_t window_end = 0;
  {
    std::lock_guard lock(probe.mu);
    window_end = probe.images.back().first;
  }
  // Boundaries of the last images of the window may still be on their way.
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(sim.running()) << sim.err();
  sim.stop();

  std::lock_guard lock(probe.mu);
  std::set<std::pair<uint64_t, uint8_t>> answered;
  for (const auto& b : probe.boundaries) answered.insert({b.image_stamp_ns, b.camera});
  size_t images = 0, missing = 0;
  std::vector<double> err;
  for (const auto& im : probe.images) {
    if (im.first <= window_start || im.first > window_end) continue;
    ++images;
    if (!answered.count(im)) {
      ++missing;
      continue;
    }
    if (im.second != 0) continue;
    const auto t = probe.truth.find(im);
    if (t == probe.truth.end() || t->second.size() != 640) continue;
    for (const auto& b : probe.boundaries) {
      if (b.image_stamp_ns != im.first || b.camera != 0) continue;
      for (int c = 0; c < 640; c += 8) {
        const double g = std::clamp<double>(t->second[static_cast<size_t>(c)], 0, 480);
        err.push_back(std::abs(std::clamp(fbtest::row_on(b.hull, c), 0.0, 480.0) - g));
      }
    }
  }
  std::cout << images << " images in the window, " << missing << " unanswered, " << err.size()
            << " upper columns compared" << std::endl;
  // Both cameras at 30 Hz for 4 s.
  EXPECT_GE(images, 150u);
  EXPECT_EQ(missing, 0u) << missing << " of " << images << " images got no boundary";
  ASSERT_GT(err.size(), 1000u);
  std::sort(err.begin(), err.end());
  EXPECT_LE(err[err.size() / 2], 2.0);
  const double within = std::count_if(err.begin(), err.end(), [](double e) { return e <= 4; }) / double(err.size());
  EXPECT_GE(within, 0.95);
}
