// CameraDevice on a V4L2 capture device (/dev/videoN): mmap streaming I/O.
#pragma once

#include <vector>

#include "services/camera/device.hpp"

namespace naostack::camera {

class V4l2Device : public CameraDevice {
public:
  explicit V4l2Device(std::string path) : path_(std::move(path)) {}
  ~V4l2Device() override { close(); }
  const std::string& name() const override { return path_; }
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
  TimestampClock timestamp_clock() const override { return clock_; }

private:
  [[noreturn]] void fail(const char* op) const;
  void unmap();
  std::string path_;
  int fd_ = -1;
  bool streaming_ = false;
  struct Mapping {
    void* start = nullptr;
    size_t length = 0;
  };
  std::vector<Mapping> buffers_;
  TimestampClock clock_ = TimestampClock::Unknown;
};

}  // namespace naostack::camera
