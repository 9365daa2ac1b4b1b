// The camera service's logic, plain C++ (no DDS): format negotiation, frame rate and controls
// from config, mmap buffer recycling, kernel timestamps mapped to the robot clock, and the camera
// matrix of each image from the nao/sensors frame nearest in time (DESIGN §4: an image carries its
// camera matrix, so it is self-contained in logs and in every consumer).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "services/camera/device.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::camera {

// V4L2 controls, applied after the format in the order of list() (manual exposure and white
// balance need the automatic modes off first).
struct Controls {
  int32_t auto_exposure;
  int32_t exposure;  // 100 us units
  int32_t gain;
  int32_t auto_white_balance;
  int32_t white_balance_temperature;  // K
  std::vector<std::pair<Control, int32_t>> list() const;
};

// Keys, limits, units and meaning: capture_table(); values: config/camera.yaml.
struct CaptureConfig {
  uint32_t width, height;
  double fps;
  size_t buffers;
  Controls controls;
  double timestamp_offset_ms;  // added to the mapped stamp (e.g. to the exposure midpoint)
};
const runtime::ParamTable<CaptureConfig>& capture_table();

// Kernel buffer timestamps -> robot clock (CLOCK_MONOTONIC, the stamp of every header).
// Monotonic stamps pass through; realtime stamps are shifted by the measured clock offset;
// unknown clocks are recognised by which clock they are near. A stamp in the future or older than
// max_age is not believable: the receive time replaces it and the mapping counts it.
class TimestampMapper {
public:
  explicit TimestampMapper(int64_t offset_ns = 0, uint64_t max_age_ns = 1'000'000'000)
      : offset_(offset_ns), max_age_(max_age_ns)
  {}
  // mono_now / real_now: the two clocks read when the buffer was dequeued.
  uint64_t map(uint64_t stamp_ns, TimestampClock clock, uint64_t mono_now, uint64_t real_now);
  uint64_t rejected() const { return rejected_; }

private:
  int64_t offset_;
  uint64_t max_age_;
  uint64_t rejected_ = 0;
};

struct Frame {
  uint32_t index = 0;
  const uint8_t* data = nullptr;
  size_t bytes = 0;
  uint64_t stamp_ns = 0;  // robot clock
  uint32_t sequence = 0;
};

struct CaptureStats {
  uint64_t frames = 0;
  uint64_t dropped = 0;       // sequence gaps (the driver lost frames)
  uint64_t short_frames = 0;  // fewer bytes than the format: requeued, not delivered
  uint64_t timeouts = 0;
  uint64_t bad_timestamps = 0;
};

// Owns the streaming state of one device. grab() hands out a filled buffer; release() returns it
// to the driver. Holding at most buffers - 1 keeps the driver filling; nothing allocates per frame.
class Capture {
public:
  Capture(CameraDevice& dev, CaptureConfig cfg)
      : dev_(dev), cfg_(std::move(cfg)), mapper_(static_cast<int64_t>(cfg_.timestamp_offset_ms * 1e6))
  {}
  ~Capture();
  // Opens, negotiates YUYV at the configured size (error naming the device and what the driver
  // offered instead), sets frame rate and controls, maps and queues the buffers, starts streaming.
  void start();
  void stop();
  bool running() const { return running_; }
  const Format& format() const { return format_; }
  double frame_rate() const { return fps_; }
  size_t buffers() const { return buffers_; }
  // Waits up to timeout_ms; false on timeout or a short frame (which is requeued at once).
  bool grab(Frame& f, int timeout_ms);
  void release(const Frame& f);
  const CaptureStats& stats() const { return stats_; }

private:
  CameraDevice& dev_;
  CaptureConfig cfg_;
  TimestampMapper mapper_;
  Format format_;
  double fps_ = 0;
  size_t buffers_ = 0;
  bool running_ = false;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  CaptureStats stats_;
};

// Recent nao/sensors frames (joint angles and torso angles by robot-clock stamp) in a fixed ring.
struct PoseSample {
  uint64_t stamp_ns = 0;
  geometry::JointAngles joints{};
  float torso_angle_x = 0, torso_angle_y = 0;
};

class PoseHistory {
public:
  explicit PoseHistory(size_t capacity = 64) : ring_(capacity) {}
  void add(const PoseSample& s);
  // Sample nearest to stamp_ns; false if none within max_gap_ns.
  bool nearest(uint64_t stamp_ns, uint64_t max_gap_ns, PoseSample& out) const;
  size_t size() const { return count_; }

private:
  std::vector<PoseSample> ring_;
  size_t next_ = 0, count_ = 0;
};

// Camera matrix for an image: from the nearest pose, or (no pose near enough) the standing pose
// with valid = false so consumers know it is a guess. Both with the robot's extrinsic calibration
// (config/camera.yaml `calibration.*`, per robot from config/robots/<robot>/camera.yaml).
geometry::CameraMatrix image_camera_matrix(const PoseHistory& h, uint64_t stamp_ns, uint64_t max_gap_ns,
                                           geometry::CameraId cam, const geometry::Intrinsics& intr,
                                           const geometry::ExtrinsicCalibration& calibration = {});

}  // namespace naostack::camera
