// The camera node over real Fast DDS with the fake (test-pattern) driver: images arrive on both
// topics at the camera rate with the camera matrix of the nao/sensors frame nearest in time; a
// camera that cannot be opened does not stop the other.
#include <cstring>
#include <memory>
#include <mutex>

#include <gtest/gtest.h>

#include "services/camera/node.hpp"
#include "services/runtime/host.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {
class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx) : Node(ctx), sensors(publish(topics::sensors))
  {
    auto on = [this](const nao::CameraImage& i) {
      std::lock_guard lock(mu);
      uint32_t in_data = 0;  // the fake device writes its sequence number into bytes 0-3
      std::memcpy(&in_data, i.data().data(), sizeof in_data);
      seen.push_back({i.camera(), i.header().stamp_ns(), geometry::from_msg(i.camera_matrix()), i.data()[0],
                      i.driver_sequence(), in_data});
    };
    subscribe(topics::camera_upper, on);
    subscribe(topics::camera_lower, on);
    subscribe(topics::camera_status, [this](const nao::CameraStatus& s) {
      std::lock_guard lock(mu);
      statuses.push_back(s);
    });
  }
  struct Seen {
    uint32_t camera;
    uint64_t stamp;
    geometry::CameraMatrix cm;
    uint8_t first;
    uint64_t driver_sequence;
    uint32_t sequence_in_data;
  };
  runtime::Publication<nao::SensorFrame>& sensors;
  std::mutex mu;
  std::vector<Seen> seen;
  std::vector<nao::CameraStatus> statuses;
};

runtime::HostOptions options(const std::vector<std::string>& nodes, const std::filesystem::path& overlay)
{
  runtime::HostOptions o;
  o.nodes = nodes;
  o.publish_status = false;
  o.overlay_dirs = {overlay};
  return o;
}

// The camera node with camera.yaml `yaml` and a probe, each in a host (participant) of its own.
struct CameraAndProbe {
  test::TempDir dir{"naostack-camtest"};
  runtime::NodeRegistry reg;
  std::unique_ptr<runtime::Host> probe_host, cam_host;
  Probe* probe = nullptr;
  explicit CameraAndProbe(const std::string& yaml)
  {
    dir.write("camera.yaml", yaml);
    reg.add<camera::CameraNode>("camera");
    reg.add<Probe>("probe");
    probe_host = std::make_unique<runtime::Host>(reg, options({"probe"}, dir.path()));
    cam_host = std::make_unique<runtime::Host>(reg, options({"camera"}, dir.path()));
    probe = &static_cast<Probe&>(probe_host->node(0));
  }
  ~CameraAndProbe()
  {
    cam_host->shutdown();
    probe_host->shutdown();
  }
};
}  // namespace

TEST(CameraNode, PublishesBothCamerasWithTheNearestCameraMatrix)
{
  CameraAndProbe run("driver: fake\nupper:\n  device: fake-upper\nlower:\n  device: fake-lower\n");
  Probe& probe = *run.probe;

  // Sensor frames at 83 Hz with the head turned 0.4 rad left and pitched 0.2 down.
  std::atomic<bool> stop{false};
  std::thread sensors([&] {
    nao::SensorFrame s;
    const auto stand = geometry::standing_joint_angles();
    for (size_t i = 0; i < stand.size(); ++i) s.position_rad()[i] = stand[i];
    s.position_rad()[geometry::HeadYaw] = 0.4f;
    s.position_rad()[geometry::HeadPitch] = 0.2f;
    while (!stop) {
      s.header().stamp_ns(runtime::now_ns());
      probe.sensors.publish(s);
      std::this_thread::sleep_for(12ms);
    }
  });
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        size_t valid[2] = {0, 0};
        for (const auto& s : probe.seen) valid[s.camera] += s.cm.valid ? 1 : 0;
        return valid[0] >= 3 && valid[1] >= 3;
      },
      15s));
  size_t before = 0;
  {
    std::lock_guard lock(probe.mu);
    before = probe.seen.size();
  }
  std::this_thread::sleep_for(2s);
  stop = true;
  sensors.join();
  std::vector<Probe::Seen> seen;
  {
    std::lock_guard lock(probe.mu);
    seen = probe.seen;
  }
  // Paced at 30 Hz per camera: about 120 images in 2 s; allow for a loaded machine.
  EXPECT_GE(seen.size() - before, 60u);
  const auto up = geometry::standing_camera_matrix(geometry::CameraId::Upper, 0.4, 0.2);
  const auto lo = geometry::standing_camera_matrix(geometry::CameraId::Lower, 0.4, 0.2);
  uint64_t last_stamp[2] = {0, 0};
  for (size_t i = before; i < seen.size(); ++i) {
    const auto& s = seen[i];
    ASSERT_TRUE(s.cm.valid);
    const auto& expect = s.camera == 0 ? up : lo;
    EXPECT_TRUE(s.cm.camera_to_ground.matrix().isApprox(expect.camera_to_ground.matrix(), 1e-5));
    EXPECT_GT(s.stamp, last_stamp[s.camera]);  // robot-clock stamps increase
    last_stamp[s.camera] = s.stamp;
    EXPECT_EQ(s.driver_sequence, s.sequence_in_data) << "driver_sequence is the device's frame number";
  }
}

TEST(CameraNode, AppliesTheRobotsCalibrationOverlayToEveryCameraMatrix)
{
  // A robot's config/robots/<robot>/camera.yaml as naostack-calibrate writes it: the camera
  // matrices in the images are the calibrated ones (geometry::camera_matrix with the corrections),
  // not the nominal ones, with and without a nao/sensors frame near the image.
  CameraAndProbe run(
      "driver: fake\nupper:\n  device: fake-upper\nlower:\n  device: fake-lower\n"
      "calibration:\n  upper: {roll_deg: -1.0, pitch_deg: 2.0, yaw_deg: 0.5}\n"
      "  lower: {roll_deg: 0.5, pitch_deg: -1.5, yaw_deg: 0.0}\n  body_roll_deg: 0.3\n  body_pitch_deg: -0.7\n");
  Probe& probe = *run.probe;
  constexpr double kDeg = M_PI / 180.0;
  geometry::ExtrinsicCalibration calib;
  calib.upper = {-1.0 * kDeg, 2.0 * kDeg, 0.5 * kDeg};
  calib.lower = {0.5 * kDeg, -1.5 * kDeg, 0.0};
  calib.body_roll_rad = 0.3 * kDeg;
  calib.body_pitch_rad = -0.7 * kDeg;

  // No sensor frame yet: the standing guess (valid false), calibrated too.
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return probe.seen.size() >= 4;
      },
      15s));
  {
    std::lock_guard lock(probe.mu);
    const auto guess = geometry::camera_matrix(geometry::CameraId::Upper, geometry::standing_joint_angles(), 0.0, 0.0,
                                               calib, geometry::Intrinsics::nao_v6());
    bool checked = false;
    for (const auto& s : probe.seen) {
      if (s.camera != 0 || s.cm.valid) continue;
      EXPECT_TRUE(s.cm.camera_to_ground.matrix().isApprox(guess.camera_to_ground.matrix(), 1e-5));
      checked = true;
    }
    EXPECT_TRUE(checked) << "no upper image before the first sensor frame";
  }

  std::atomic<bool> stop{false};
  geometry::JointAngles joints = geometry::standing_joint_angles();
  joints[geometry::HeadYaw] = -0.3f;
  joints[geometry::HeadPitch] = 0.25f;
  const float torso_x = 0.02f, torso_y = -0.03f;
  std::thread sensors([&] {
    nao::SensorFrame s;
    for (size_t i = 0; i < joints.size(); ++i) s.position_rad()[i] = joints[i];
    s.angles_rad()[0] = torso_x;
    s.angles_rad()[1] = torso_y;
    while (!stop) {
      s.header().stamp_ns(runtime::now_ns());
      probe.sensors.publish(s);
      std::this_thread::sleep_for(12ms);
    }
  });
  const bool got = test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        size_t valid[2] = {0, 0};
        for (const auto& s : probe.seen) valid[s.camera] += s.cm.valid ? 1 : 0;
        return valid[0] >= 3 && valid[1] >= 3;
      },
      15s);
  stop = true;
  sensors.join();
  ASSERT_TRUE(got);
  const auto intr = geometry::Intrinsics::nao_v6();
  const auto up = geometry::camera_matrix(geometry::CameraId::Upper, joints, torso_x, torso_y, calib, intr);
  const auto lo = geometry::camera_matrix(geometry::CameraId::Lower, joints, torso_x, torso_y, calib, intr);
  const auto nominal = geometry::camera_matrix(geometry::CameraId::Upper, joints, torso_x, torso_y, intr);
  std::lock_guard lock(probe.mu);
  for (const auto& s : probe.seen) {
    if (!s.cm.valid) continue;
    const auto& expect = s.camera == 0 ? up : lo;
    EXPECT_TRUE(s.cm.camera_to_ground.matrix().isApprox(expect.camera_to_ground.matrix(), 1e-5));
    if (s.camera == 0) {
      // And it is not the nominal one: the horizon lies 2 deg of pitch (about 20 px) higher up.
      EXPECT_LT(*geometry::horizon_row(s.cm), *geometry::horizon_row(nominal) - 15.0);
    }
  }
}

TEST(CameraNode, StatusCountsTheFramesTheDriverLost)
{
  // The fake driver loses every 5th frame (sequence 4, 9, ...): a quarter as many as it delivers.
  CameraAndProbe run(
      "driver: fake\nfake_drop_every: 5\nstatus_period_s: 0.5\nupper:\n  device: fake-upper\n"
      "lower:\n  enabled: false\n  device: fake-lower\n");
  Probe& probe = *run.probe;
  auto last_status = [&] {
    std::lock_guard lock(probe.mu);
    return probe.statuses.empty() ? nao::CameraStatus() : probe.statuses.back();
  };
  ASSERT_TRUE(test::wait_until(
      [&] {
        const auto s = last_status();
        return !s.cameras().empty() && s.cameras()[0].frames() >= 40;
      },
      15s));
  const nao::CameraStatus s = last_status();
  ASSERT_EQ(s.cameras().size(), 2u);
  const nao::CameraState& up = s.cameras()[0];
  EXPECT_EQ(up.camera(), 0);
  EXPECT_TRUE(up.enabled());
  EXPECT_TRUE(up.streaming());
  EXPECT_EQ(up.device().to_string(), "fake-upper");
  EXPECT_EQ(up.restarts(), 0u);
  EXPECT_EQ(up.short_frames(), 0u);
  EXPECT_EQ(up.last_error().size(), 0u);
  // Drops are counted from the sequence gaps: for 4 frames delivered, 1 lost (give or take the
  // frame in flight at the moment of the status).
  EXPECT_GE(up.dropped() * 4 + 4, up.frames());
  EXPECT_LE(up.dropped() * 4, up.frames() + 4);
  EXPECT_GT(up.dropped(), 5u);
  // 30 Hz less a fifth lost: 24 frames a second over the time between two statuses; a loaded
  // machine delivers fewer, or frames owed from a stall in a burst.
  EXPECT_GT(up.rate_hz(), 5.f);
  EXPECT_LT(up.rate_hz(), 40.f);
  const nao::CameraState& lo = s.cameras()[1];
  EXPECT_EQ(lo.camera(), 1);
  EXPECT_FALSE(lo.enabled());
  EXPECT_FALSE(lo.streaming());
  EXPECT_EQ(lo.device().to_string(), "fake-lower");
  // The images' driver_sequence shows the same gaps: no sequence number that is 4 mod 5.
  {
    std::lock_guard lock(probe.mu);
    ASSERT_FALSE(probe.seen.empty());
    for (const auto& i : probe.seen) EXPECT_NE(i.driver_sequence % 5, 4u) << i.driver_sequence;
  }
}

TEST(CameraNode, AFrozenCameraIsOpenButNotStreaming)
{
  // The fake driver delivers 10 frames and then none, still open (VIDIOC_DQBUF times out).
  CameraAndProbe run(
      "driver: fake\nfake_stall_after: 10\nstall_s: 0.5\nstatus_period_s: 0.2\n"
      "upper:\n  device: fake-upper\nlower:\n  enabled: false\n");
  Probe& probe = *run.probe;
  // First streaming with its 10 frames, then not streaming: open, no error, timeouts counting.
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        for (const auto& s : probe.statuses)
          if (!s.cameras().empty() && s.cameras()[0].streaming() && s.cameras()[0].frames() > 0) return true;
        return false;
      },
      10s));
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        const auto& s = probe.statuses.back();
        return !s.cameras().empty() && s.cameras()[0].frames() == 10 && !s.cameras()[0].streaming() &&
               s.cameras()[0].timeouts() >= 3;
      },
      10s));
  {
    std::lock_guard lock(probe.mu);
    const auto& up = probe.statuses.back().cameras()[0];
    EXPECT_TRUE(up.enabled());
    EXPECT_EQ(up.restarts(), 0u);
    EXPECT_EQ(up.last_error().size(), 0u) << "open, no device error: only silent";
    EXPECT_EQ(up.rate_hz(), 0.f);
  }
}

TEST(CameraNode, BadParametersAreErrorsNamingTheKey)
{
  test::TempDir dir("naostack-camtest");
  runtime::NodeRegistry reg;
  reg.add<camera::CameraNode>("camera");
  auto refused = [&](const std::string& yaml, const std::string& key) {
    dir.write("camera.yaml", yaml);
    try {
      runtime::Host host(reg, options({"camera"}, dir.path()));
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const runtime::ParamError& e) {
      EXPECT_EQ(e.key(), key) << yaml;
    }
  };
  refused("driver: fake\nwidth: 1280\nheight: 960\n", "width");
  refused("driver: webcam\n", "driver");
  refused("driver: fake\nfake_drop_every: 1\n", "fake_drop_every");  // every frame lost: never a frame
  refused("driver: v4l2\nfake_drop_every: 5\n", "fake_drop_every");  // only the fake driver loses on request
  refused("status_period_s: 0\n", "status_period_s");
  refused("status_period_s: 3\n", "status_period_s");  // health would take the node as gone between two
  refused("stall_s: 0\n", "stall_s");
  refused("driver: v4l2\nfake_stall_after: 3\n", "fake_stall_after");
}

TEST(CameraNode, MissingDeviceKeepsTheNodeRunningAndRetrying)
{
  test::TempDir dir("naostack-camtest");
  dir.write("camera.yaml",
            "retry_s: 0.1\nupper:\n  device: " + (dir / "no-video0").string() + "\nlower:\n  enabled: false\n");
  runtime::NodeRegistry reg;
  reg.add<camera::CameraNode>("camera");
  reg.add<Probe>("probe");
  runtime::Host probe_host(reg, options({"probe"}, dir.path()));
  auto start = std::chrono::steady_clock::now();
  {
    runtime::Host cam_host(reg, options({"camera"}, dir.path()));  // v4l2 on a missing device
    auto& probe = static_cast<Probe&>(probe_host.node(0));
    // The status says the camera is not streaming and why, naming the device.
    ASSERT_TRUE(test::wait_until(
        [&] {
          std::lock_guard lock(probe.mu);
          return !probe.statuses.empty() && probe.statuses.back().cameras().size() == 2 &&
                 probe.statuses.back().cameras()[0].last_error().size() > 0;
        },
        10s));
    std::lock_guard lock(probe.mu);
    EXPECT_TRUE(probe.seen.empty());
    const nao::CameraState& up = probe.statuses.back().cameras()[0];
    EXPECT_TRUE(up.enabled());
    EXPECT_FALSE(up.streaming());
    EXPECT_EQ(up.frames(), 0u);
    EXPECT_NE(up.last_error().to_string().find("no-video0"), std::string::npos) << up.last_error().to_string();
    EXPECT_FALSE(probe.statuses.back().cameras()[1].enabled());
    cam_host.shutdown();  // the retry loop stops promptly
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
  probe_host.shutdown();
}
