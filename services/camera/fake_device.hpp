// A scripted V4L2-like driver: the formats, sizes, frame rates, buffer counts and timestamp
// clocks it accepts are options, it adjusts requests the way drivers do (nearest size, its own
// format), enforces the queue/dequeue protocol (a buffer the application holds is not refilled;
// queuing a queued buffer is an error) and fills frames with a test pattern whose first bytes
// carry the sequence number. Unit tests drive the capture logic with it; with driver "fake" the
// camera service runs it as a test-pattern camera on machines without one.
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <set>
#include <vector>

#include "services/camera/device.hpp"

namespace naostack::camera {

struct FakeDeviceOptions {
  std::vector<std::pair<uint32_t, uint32_t>> sizes{{640, 480}, {1280, 960}};
  std::vector<uint32_t> formats{kYuyv};
  double max_fps = 30.0;
  size_t max_buffers = 8;
  TimestampClock clock = TimestampClock::Monotonic;
  int64_t clock_offset_ns = 0;  // added to CLOCK_MONOTONIC for the stamps
  bool fail_open = false;
  std::set<Control> missing_controls;
  bool paced = false;                 // true: frames come at the frame rate (real time)
  std::set<uint32_t> drop_sequences;  // driver-side drops: these sequence numbers never arrive
  uint32_t drop_every = 0;            // and every Nth (sequence N-1, 2N-1, ...; 0: none; N >= 2)
  uint32_t stall_after = 0;           // a frozen camera: after this many frames, open but no frame ever (0: never)
  uint32_t short_frame_every = 0;     // every Nth frame has half its bytes (0: never)
};

class FakeDevice : public CameraDevice {
public:
  explicit FakeDevice(std::string name = "fake", FakeDeviceOptions o = {}) : name_(std::move(name)), opt_(std::move(o))
  {}
  const std::string& name() const override { return name_; }
  void open() override;
  void close() override;
  Format set_format(const Format& want) override;
  double set_frame_rate(double fps) override;
  void set_control(Control c, int32_t value) override;
  size_t request_buffers(size_t count) override;
  void queue(uint32_t index) override;
  void start() override;
  void stop() override;
  bool dequeue(Buffer& out, int timeout_ms) override;
  TimestampClock timestamp_clock() const override { return opt_.clock; }

  // What the application did, for tests.
  const std::map<Control, int32_t>& controls() const { return controls_; }
  size_t queued() const { return queued_.size(); }
  size_t held_by_app() const { return held_.size(); }
  bool streaming() const { return streaming_; }
  uint32_t frames_produced() const { return sequence_; }

private:
  void check_open(const char* op) const;
  std::string name_;
  FakeDeviceOptions opt_;
  bool open_ = false, streaming_ = false;
  Format format_;
  double fps_ = 30.0;
  std::vector<std::vector<uint8_t>> buffers_;
  std::deque<uint32_t> queued_;
  std::set<uint32_t> held_;
  std::map<Control, int32_t> controls_;
  uint32_t sequence_ = 0;
  uint32_t delivered_ = 0;  // since start
  uint64_t start_ns_ = 0;
};

}  // namespace naostack::camera
