// Health's `camera` warning against real processes (issue 20): the simulator falling behind its
// camera rate on a busy machine is the simulator's figure (CameraState.not_rendered), not a
// camera drop, and raises no warning; a real camera losing frames in its driver (the camera
// node's fake driver with fault injection) and images that stop coming (the simulator frozen)
// still do.
#include <gtest/gtest.h>

#include <signal.h>

#include <optional>
#include <thread>
#include <vector>

#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using naostack::test::Process;
using namespace std::chrono_literals;

namespace {

class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx) : Node(ctx)
  {
    subscribe(topics::camera_status, [this](const nao::CameraStatus& s) {
      std::lock_guard l(mu);
      status = s;
    });
    subscribe(topics::health, [this](const nao::RobotHealth& h) {
      std::lock_guard l(mu);
      healths.push_back({runtime::now_ns(), h, status});
    });
  }
  struct Seen {
    uint64_t t_ns;
    nao::RobotHealth health;
    std::optional<nao::CameraStatus> status;  // the newest camera status when it came
  };
  std::mutex mu;
  std::optional<nao::CameraStatus> status;
  std::vector<Seen> healths;
};

uint64_t total(const nao::CameraStatus& s, bool not_rendered)
{
  uint64_t n = 0;
  for (const auto& c : s.cameras()) n += not_rendered ? c.not_rendered() : c.dropped();
  return n;
}

struct CameraRun {
  naostack::test::TempDir dir{"naostack-health-camera"};
  std::string robot = "cambot" + std::to_string(::getpid());
  runtime::Participant participant{[this] {
    runtime::ParticipantOptions po;
    po.robot = robot;
    return po;
  }()};
  runtime::Params empty = runtime::Params::from_string("", "test");
  runtime::NodeContext ctx{participant, empty, "probe", false};
  Probe probe{ctx};
};

}  // namespace

TEST(HealthCamera, SimulatorRenderLagIsItsOwnFigureAndRaisesNoCameraWarningButFrozenImagesDo)
{
  CameraRun r;
  // Both cameras at the highest rate the simulator takes, with ground truth, in the scenario that
  // costs most to render (nao_crowded: NAO-shaped robots, shadows, textures), on one CPU that two
  // busy loops share with it: the busy machine this is about, made on purpose. A quiet machine
  // alone kept up with the default scenario (CI saw 1 frame not rendered in 12 s) and nearly
  // with this one (4 ms a frame), so the test would prove nothing there (checked below).
  r.dir.write("ov/sim.yaml", "camera:\n  rate_hz: 120.0\n");
  Process busy1({"/usr/bin/taskset", "-c", "0", "/bin/sh", "-c", "while :; do :; done"});
  Process busy2({"/usr/bin/taskset", "-c", "0", "/bin/sh", "-c", "while :; do :; done"});
  Process sim({"/usr/bin/taskset", "-c", "0", naostack::test::bin("naostack-sim"), "--no-lola", "--scenario",
               "nao_crowded", "--overlay", (r.dir / "ov").string(), "--robot", r.robot});
  Process health({naostack::test::bin("naostack-node"), "health", "--robot", r.robot});

  // Health's drop window is 10 s (config/health.yaml lost_frames_window_s) and it allows 3
  // drops in it: 12 s of lag is far past what a camera may lose.
  const auto t_start = runtime::now_ns();
  std::this_thread::sleep_for(12s);
  {
    std::lock_guard l(r.probe.mu);
    ASSERT_TRUE(r.probe.status) << "no nao/camera_status from the simulator";
    EXPECT_GT(total(*r.probe.status, true), 20u) << "the simulator kept up at 2 x 120 Hz on one CPU: no lag to test";
    EXPECT_EQ(total(*r.probe.status, false), 0u) << "render lag reported as camera drops";
    size_t checked = 0;
    for (const auto& s : r.probe.healths) {
      if (s.t_ns - t_start < 3'000'000'000ull || !s.status) continue;  // health has heard the cameras by then
      ++checked;
      EXPECT_FALSE(s.health.warnings() & nao::WARN_CAMERA)
          << "camera warning with " << total(*s.status, true) << " frames not rendered and " << total(*s.status, false)
          << " dropped";
      EXPECT_EQ(s.health.camera_dropped(), 0u);
      EXPECT_EQ(s.health.cameras_streaming(), 2);
    }
    EXPECT_GE(checked, 5u) << "team/health at 1 Hz";
    std::cout << "not rendered after 12 s: " << total(*r.probe.status, true) << ", team/health checked " << checked
              << "\n";
  }

  // Frozen: no images and no camera status. That is a camera fault again, and warns.
  sim.signal(SIGSTOP);
  const size_t before = [&] {
    std::lock_guard l(r.probe.mu);
    return r.probe.healths.size();
  }();
  const bool warned = naostack::test::wait_until(
      [&] {
        std::lock_guard l(r.probe.mu);
        for (size_t i = before; i < r.probe.healths.size(); ++i) {
          if (r.probe.healths[i].health.warnings() & nao::WARN_CAMERA) return true;
        }
        return false;
      },
      10s);
  sim.signal(SIGCONT);
  EXPECT_TRUE(warned) << "no camera warning while the simulated cameras were frozen";
  EXPECT_EQ(health.stop(), 0);
  EXPECT_EQ(sim.stop(), 0);
}

TEST(HealthCamera, ARealCameraLosingFramesInItsDriverWarns)
{
  CameraRun r;
  // The camera node's paced fake driver loses every 5th frame: a sequence gap, as a V4L2 device
  // that misses frames.
  r.dir.write("ov/camera.yaml", "driver: fake\nfake_drop_every: 5\n");
  Process camera(
      {naostack::test::bin("naostack-node"), "camera", "--overlay", (r.dir / "ov").string(), "--robot", r.robot});
  Process health({naostack::test::bin("naostack-node"), "health", "--robot", r.robot});
  const bool warned = naostack::test::wait_until(
      [&] {
        std::lock_guard l(r.probe.mu);
        for (const auto& s : r.probe.healths) {
          if ((s.health.warnings() & nao::WARN_CAMERA) && s.health.camera_dropped() > 3) return true;
        }
        return false;
      },
      20s);
  std::lock_guard l(r.probe.mu);
  EXPECT_TRUE(warned) << "no camera warning for a driver losing a fifth of its frames (camera status "
                      << (r.probe.status ? std::to_string(total(*r.probe.status, false)) : "none") << " dropped)";
  if (r.probe.status) {
    EXPECT_EQ(total(*r.probe.status, true), 0u) << "a real camera renders nothing";
  }
}
