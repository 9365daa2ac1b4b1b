// The one small interface between the camera service and a camera: what V4L2 offers, reduced
// to what the service uses (format negotiation, frame rate, controls, mmap buffers, stream,
// dequeue/queue). V4l2Device implements it on /dev/videoN; FakeDevice (fake_device.hpp) is a
// scripted driver for tests and a test-pattern camera for machines without one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace naostack::camera {

// Errors name the device and the operation: "/dev/video0: VIDIOC_S_FMT: Invalid argument".
class DeviceError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

constexpr uint32_t fourcc(char a, char b, char c, char d)
{
  return static_cast<uint32_t>(a) | (static_cast<uint32_t>(b) << 8) | (static_cast<uint32_t>(c) << 16) |
         (static_cast<uint32_t>(d) << 24);
}
constexpr uint32_t kYuyv = fourcc('Y', 'U', 'Y', 'V');
std::string fourcc_name(uint32_t f);

struct Format {
  uint32_t width = 0, height = 0;
  uint32_t pixel_format = kYuyv;
  uint32_t bytes_per_line = 0;  // set by the driver
  uint32_t size_image = 0;      // set by the driver
};

// Which clock the driver stamps buffers with (V4L2_BUF_FLAG_TIMESTAMP_*).
enum class TimestampClock : uint8_t { Monotonic, Realtime, Unknown };

// Controls by name, mapped to V4L2 ids by the device.
enum class Control : uint8_t { AutoExposure, Exposure, Gain, AutoWhiteBalance, WhiteBalanceTemperature };
const char* control_name(Control c);

// A filled buffer, valid until it is queued again.
struct Buffer {
  uint32_t index = 0;
  const uint8_t* data = nullptr;
  size_t bytes_used = 0;
  uint64_t timestamp_ns = 0;  // driver stamp, in timestamp_clock()
  uint32_t sequence = 0;      // driver frame counter (gaps: dropped frames)
};

class CameraDevice {
public:
  virtual ~CameraDevice() = default;
  virtual const std::string& name() const = 0;
  virtual void open() = 0;
  virtual void close() = 0;
  // VIDIOC_S_FMT: asks for `want`; returns what the driver set (it may change size or format).
  virtual Format set_format(const Format& want) = 0;
  // VIDIOC_S_PARM: frames per second; returns what the driver set.
  virtual double set_frame_rate(double fps) = 0;
  // VIDIOC_S_CTRL; throws DeviceError when the control is missing or the value refused.
  virtual void set_control(Control c, int32_t value) = 0;
  // VIDIOC_REQBUFS + mmap: returns the number of buffers granted (may be fewer or more).
  virtual size_t request_buffers(size_t count) = 0;
  virtual void queue(uint32_t index) = 0;  // VIDIOC_QBUF
  virtual void start() = 0;                // VIDIOC_STREAMON
  virtual void stop() = 0;                 // VIDIOC_STREAMOFF (all buffers return to the app)
  // Waits up to timeout_ms for a filled buffer (poll + VIDIOC_DQBUF); false on timeout.
  virtual bool dequeue(Buffer& out, int timeout_ms) = 0;
  virtual TimestampClock timestamp_clock() const = 0;
};

}  // namespace naostack::camera
