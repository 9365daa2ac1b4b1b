// "Hot paths allocate nothing": after the first frame, World::at, Renderer::render and
// Renderer::ground_truth make no heap allocation (operator new counted in this thread).
// Replacing the global allocation functions: GCC cannot see that new and free pair up here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include <gtest/gtest.h>

#include "sim/render/render.hpp"

namespace {
thread_local bool t_counting = false;
std::atomic<uint64_t> g_allocs{0};
}  // namespace

void* operator new(size_t n)
{
  if (t_counting) ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n)
{
  return operator new(n);
}
void operator delete(void* p) noexcept
{
  std::free(p);
}
void operator delete[](void* p) noexcept
{
  std::free(p);
}
void operator delete(void* p, size_t) noexcept
{
  std::free(p);
}
void operator delete[](void* p, size_t) noexcept
{
  std::free(p);
}

using namespace naostack;

TEST(SimRenderHotPath, RenderAndGroundTruthAllocateNothingAfterTheFirstFrame)
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  const std::filesystem::path dir = std::filesystem::path(c ? c : "config") / "scenarios";
  for (const char* name : {"crowded_field", "walk_past_obstacles", "neighbour_field", "nao_crowded", "nao_sun_shadows",
                           "nao_drift_jpeg"}) {
    sim::World world(sim::load_scenario(dir / (std::string(name) + ".yaml")));
    sim::Renderer r(world);
    std::vector<uint8_t> img(r.frame_bytes());
    sim::WorldState s;
    sim::GroundTruthFrame gt;
    auto frame = [&](int i) {
      world.at(0.1 * i, s);
      for (auto cam : {geometry::CameraId::Upper, geometry::CameraId::Lower}) {
        const auto cm = world.camera_matrix(s, cam);
        r.render(s, cm, static_cast<uint64_t>(i), img.data());
        r.ground_truth(s, cm, gt);
      }
    };
    frame(0);  // warm-up: buffers reach their size
    g_allocs = 0;
    t_counting = true;
    for (int i = 1; i <= 20; ++i) frame(i);
    t_counting = false;
    EXPECT_EQ(g_allocs.load(), 0u) << name;
  }
}
