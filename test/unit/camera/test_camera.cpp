// Camera service logic against the fake device: format negotiation, controls, buffer
// recycling, dropped and short frames, timestamp mapping, camera matrix from the nearest pose.
#include <cstring>
#include <ctime>

#include <gtest/gtest.h>

#include "services/camera/camera.hpp"
#include "services/camera/fake_device.hpp"
#include "services/runtime/params.hpp"

using namespace naostack;
using namespace naostack::camera;

namespace {
// What the robot runs: config/camera.yaml (640x480 YUYV at 30 Hz, 4 buffers, manual exposure).
CaptureConfig capture_config()
{
  return capture_table().read(runtime::Params::load(runtime::config_dir() / "camera.yaml"));
}

uint64_t clock_ns(clockid_t id)
{
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

std::string start_error(FakeDeviceOptions o, CaptureConfig cfg = capture_config())
{
  FakeDevice dev("/dev/video9", std::move(o));
  Capture cap(dev, cfg);
  try {
    cap.start();
  } catch (const DeviceError& e) {
    EXPECT_FALSE(cap.running());
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CameraCapture, NegotiatesYuyvAtTheConfiguredSize)
{
  FakeDevice dev("/dev/video0");
  CaptureConfig cfg = capture_config();
  cfg.fps = 30;
  Capture cap(dev, cfg);
  cap.start();
  EXPECT_TRUE(cap.running());
  EXPECT_EQ(cap.format().pixel_format, kYuyv);
  EXPECT_EQ(cap.format().width, 640u);
  EXPECT_EQ(cap.format().height, 480u);
  EXPECT_EQ(cap.format().bytes_per_line, 1280u);
  EXPECT_DOUBLE_EQ(cap.frame_rate(), 30.0);
  cap.stop();
  EXPECT_FALSE(dev.streaming());
}

TEST(CameraCapture, RefusedFormatOrSizeIsAClearError)
{
  FakeDeviceOptions mjpg;
  mjpg.formats = {fourcc('M', 'J', 'P', 'G')};
  const std::string e1 = start_error(mjpg);
  EXPECT_NE(e1.find("/dev/video9"), std::string::npos) << e1;
  EXPECT_NE(e1.find("wants YUYV 640x480"), std::string::npos) << e1;
  EXPECT_NE(e1.find("offers MJPG"), std::string::npos) << e1;
  FakeDeviceOptions big;
  big.sizes = {{1280, 960}};
  EXPECT_NE(start_error(big).find("YUYV 1280x960"), std::string::npos);
  FakeDeviceOptions absent;
  absent.fail_open = true;
  EXPECT_NE(start_error(absent).find("/dev/video9: open"), std::string::npos);
  FakeDeviceOptions one;
  one.max_buffers = 1;
  EXPECT_NE(start_error(one).find("granted 1 buffers"), std::string::npos);
}

TEST(CameraCapture, FrameRateIsWhatTheDriverGrants)
{
  FakeDeviceOptions o;
  o.max_fps = 15;
  FakeDevice dev("d", o);
  Capture cap(dev, capture_config());
  cap.start();
  EXPECT_DOUBLE_EQ(cap.frame_rate(), 15.0);
}

TEST(CameraCapture, ControlsAreAppliedAndMissingOnesNamed)
{
  // config/camera.yaml's controls: manual exposure 100, gain 32, white balance 4500 K.
  CaptureConfig cfg = capture_config();
  FakeDevice dev("d");
  Capture cap(dev, cfg);
  cap.start();
  ASSERT_EQ(dev.controls().size(), 5u);
  EXPECT_EQ(dev.controls().at(Control::Exposure), 100);
  EXPECT_EQ(dev.controls().at(Control::WhiteBalanceTemperature), 4500);
  FakeDeviceOptions o;
  o.missing_controls = {Control::Gain};
  const std::string e = start_error(o, cfg);
  EXPECT_NE(e.find("gain = 32"), std::string::npos) << e;
}

TEST(CameraCapture, BuffersAreRecycled)
{
  FakeDevice dev("d");
  CaptureConfig cfg = capture_config();
  cfg.buffers = 4;
  Capture cap(dev, cfg);
  cap.start();
  EXPECT_EQ(cap.buffers(), 4u);
  EXPECT_EQ(dev.queued(), 4u);
  std::vector<Frame> held;
  for (uint32_t i = 0; i < 4; ++i) {
    Frame f;
    ASSERT_TRUE(cap.grab(f, 100));
    EXPECT_EQ(f.sequence, i);
    uint32_t seq = 0;
    std::memcpy(&seq, f.data, 4);
    EXPECT_EQ(seq, i);  // the buffer holds that frame
    EXPECT_EQ(f.bytes, 640u * 480u * 2u);
    held.push_back(f);
  }
  EXPECT_EQ(dev.queued(), 0u);
  EXPECT_EQ(dev.held_by_app(), 4u);
  // Every buffer held: the driver has nothing to fill.
  Frame none;
  EXPECT_FALSE(cap.grab(none, 20));
  EXPECT_EQ(cap.stats().timeouts, 1u);
  cap.release(held[1]);
  EXPECT_EQ(dev.queued(), 1u);
  Frame f;
  ASSERT_TRUE(cap.grab(f, 100));
  EXPECT_EQ(f.index, held[1].index);  // the released buffer comes back
  EXPECT_EQ(f.sequence, 4u);
  // Releasing twice is the protocol error a driver reports.
  cap.release(f);
  EXPECT_THROW(cap.release(f), DeviceError);
  // Steady state: grab/release forever on the same 4 buffers.
  for (auto& h : {held[0], held[2], held[3]}) cap.release(h);
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(cap.grab(f, 100));
    EXPECT_LT(f.index, 4u);
    cap.release(f);
  }
  EXPECT_EQ(dev.queued(), 4u);
  EXPECT_EQ(cap.stats().frames, 55u);
}

TEST(CameraCapture, CountsDroppedAndRequeuesShortFrames)
{
  FakeDeviceOptions o;
  o.drop_sequences = {3, 4, 9};
  o.short_frame_every = 5;  // sequences 4 (dropped anyway), 9 (dropped), 14, ...
  FakeDevice dev("d", o);
  Capture cap(dev, capture_config());
  cap.start();
  int delivered = 0;
  for (int i = 0; i < 20; ++i) {
    Frame f;
    if (cap.grab(f, 100)) {
      ++delivered;
      cap.release(f);
    }
    EXPECT_EQ(dev.queued(), 4u);  // short frames went straight back to the driver
  }
  EXPECT_EQ(cap.stats().dropped, 3u);
  EXPECT_GE(cap.stats().short_frames, 2u);
  EXPECT_EQ(static_cast<uint64_t>(delivered), cap.stats().frames);
  EXPECT_EQ(cap.stats().frames + cap.stats().short_frames, 20u);
}

TEST(CameraTimestamps, MapsKernelStampsToTheRobotClock)
{
  const uint64_t mono = 5'000'000'000'000ull, real = 1'700'000'000'000'000'000ull;
  TimestampMapper m;
  EXPECT_EQ(m.map(mono - 3'000'000, TimestampClock::Monotonic, mono, real), mono - 3'000'000);
  EXPECT_EQ(m.map(real - 7'000'000, TimestampClock::Realtime, mono, real), mono - 7'000'000);
  // Unknown clock: recognised by which clock the stamp is near.
  EXPECT_EQ(m.map(real - 2'000'000, TimestampClock::Unknown, mono, real), mono - 2'000'000);
  EXPECT_EQ(m.map(mono - 2'000'000, TimestampClock::Unknown, mono, real), mono - 2'000'000);
  EXPECT_EQ(m.rejected(), 0u);
  // Not believable: in the future, zero, or older than a second -> the receive time.
  EXPECT_EQ(m.map(mono + 50'000'000, TimestampClock::Monotonic, mono, real), mono);
  EXPECT_EQ(m.map(0, TimestampClock::Monotonic, mono, real), mono);
  EXPECT_EQ(m.map(mono - 2'000'000'000, TimestampClock::Monotonic, mono, real), mono);
  EXPECT_EQ(m.rejected(), 3u);
  // Configured offset (e.g. to the middle of the exposure).
  TimestampMapper off(-5'000'000);
  EXPECT_EQ(off.map(mono - 1'000'000, TimestampClock::Monotonic, mono, real), mono - 6'000'000);
}

TEST(CameraTimestamps, RealtimeDriverStampsLandOnTheRobotClock)
{
  FakeDeviceOptions o;
  o.clock = TimestampClock::Realtime;
  o.clock_offset_ns = static_cast<int64_t>(clock_ns(CLOCK_REALTIME)) - static_cast<int64_t>(clock_ns(CLOCK_MONOTONIC));
  FakeDevice dev("d", o);
  Capture cap(dev, capture_config());
  cap.start();
  Frame f;
  ASSERT_TRUE(cap.grab(f, 100));
  const uint64_t now = clock_ns(CLOCK_MONOTONIC);
  EXPECT_LE(f.stamp_ns, now);
  EXPECT_GT(f.stamp_ns, now - 50'000'000);
  EXPECT_EQ(cap.stats().bad_timestamps, 0u);
}

TEST(CameraPose, NearestSensorFrameGivesTheCameraMatrix)
{
  PoseHistory h(4);
  for (int i = 0; i < 6; ++i) {
    PoseSample p;
    p.stamp_ns = 1'000'000'000ull + static_cast<uint64_t>(i) * 12'000'000ull;
    p.joints = geometry::standing_joint_angles();
    p.joints[geometry::HeadYaw] = 0.1f * static_cast<float>(i);
    h.add(p);
  }
  EXPECT_EQ(h.size(), 4u);
  PoseSample out;
  ASSERT_TRUE(h.nearest(1'000'000'000ull + 37'000'000ull, 50'000'000ull, out));
  EXPECT_FLOAT_EQ(out.joints[geometry::HeadYaw], 0.3f);           // 36 ms is nearest to 37 ms
  EXPECT_FALSE(h.nearest(1'000'000'000ull, 10'000'000ull, out));  // 0 and 12 ms were overwritten
  const auto intr = geometry::Intrinsics::nao_v6();
  const auto cm =
      image_camera_matrix(h, 1'000'000'000ull + 60'000'000ull, 50'000'000ull, geometry::CameraId::Upper, intr);
  EXPECT_TRUE(cm.valid);
  const auto expect = geometry::standing_camera_matrix(geometry::CameraId::Upper, 0.5f, 0.0);
  EXPECT_TRUE(cm.camera_to_ground.matrix().isApprox(expect.camera_to_ground.matrix(), 1e-6));
  // No sensor frame near the image: the standing pose, marked as a guess.
  const auto guess = image_camera_matrix(h, 5'000'000'000ull, 50'000'000ull, geometry::CameraId::Lower, intr);
  EXPECT_FALSE(guess.valid);
  EXPECT_NEAR(guess.height_m(), geometry::standing_camera_matrix(geometry::CameraId::Lower).height_m(), 1e-9);
}
