#include "services/camera/v4l2_device.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace naostack::camera {

namespace {
int xioctl(int fd, unsigned long req, void* arg)
{
  int r;
  do {
    r = ::ioctl(fd, req, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

uint32_t v4l2_id(Control c)
{
  switch (c) {
    case Control::AutoExposure:
      return V4L2_CID_EXPOSURE_AUTO;
    case Control::Exposure:
      return V4L2_CID_EXPOSURE_ABSOLUTE;
    case Control::Gain:
      return V4L2_CID_GAIN;
    case Control::AutoWhiteBalance:
      return V4L2_CID_AUTO_WHITE_BALANCE;
    case Control::WhiteBalanceTemperature:
      return V4L2_CID_WHITE_BALANCE_TEMPERATURE;
  }
  return 0;
}
}  // namespace

void V4l2Device::fail(const char* op) const
{
  throw DeviceError(path_ + ": " + op + ": " + std::strerror(errno));
}

void V4l2Device::open()
{
  if (fd_ >= 0) return;
  fd_ = ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) fail("open");
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) {
    const int e = errno;
    close();
    errno = e;
    fail("VIDIOC_QUERYCAP");
  }
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    close();
    throw DeviceError(path_ + ": not a streaming video capture device");
  }
}

void V4l2Device::close()
{
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &t);
    streaming_ = false;
  }
  unmap();
  ::close(fd_);
  fd_ = -1;
}

void V4l2Device::unmap()
{
  for (auto& m : buffers_)
    if (m.start && m.start != MAP_FAILED) ::munmap(m.start, m.length);
  buffers_.clear();
}

Format V4l2Device::set_format(const Format& want)
{
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.width = want.width;
  f.fmt.pix.height = want.height;
  f.fmt.pix.pixelformat = want.pixel_format;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &f) < 0) fail("VIDIOC_S_FMT");
  Format got;
  got.width = f.fmt.pix.width;
  got.height = f.fmt.pix.height;
  got.pixel_format = f.fmt.pix.pixelformat;
  got.bytes_per_line = f.fmt.pix.bytesperline;
  got.size_image = f.fmt.pix.sizeimage;
  return got;
}

double V4l2Device::set_frame_rate(double fps)
{
  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  p.parm.capture.timeperframe.numerator = 1000;
  p.parm.capture.timeperframe.denominator = static_cast<uint32_t>(std::lround(fps * 1000));
  if (xioctl(fd_, VIDIOC_S_PARM, &p) < 0) fail("VIDIOC_S_PARM");
  const auto& tpf = p.parm.capture.timeperframe;
  return tpf.numerator ? static_cast<double>(tpf.denominator) / tpf.numerator : 0.0;
}

void V4l2Device::set_control(Control c, int32_t value)
{
  v4l2_control ctl{};
  ctl.id = v4l2_id(c);
  ctl.value = value;
  if (xioctl(fd_, VIDIOC_S_CTRL, &ctl) < 0) {
    throw DeviceError(path_ + ": VIDIOC_S_CTRL " + control_name(c) + " = " + std::to_string(value) + ": " +
                      std::strerror(errno));
  }
}

size_t V4l2Device::request_buffers(size_t count)
{
  unmap();
  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0) fail("VIDIOC_REQBUFS");
  buffers_.resize(req.count);
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) fail("VIDIOC_QUERYBUF");
    buffers_[i].length = b.length;
    buffers_[i].start = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (buffers_[i].start == MAP_FAILED) fail("mmap");
    clock_ = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC ? TimestampClock::Monotonic
                                                                                           : TimestampClock::Unknown;
  }
  return req.count;
}

void V4l2Device::queue(uint32_t index)
{
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  if (xioctl(fd_, VIDIOC_QBUF, &b) < 0) fail("VIDIOC_QBUF");
}

void V4l2Device::start()
{
  v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &t) < 0) fail("VIDIOC_STREAMON");
  streaming_ = true;
}

void V4l2Device::stop()
{
  v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (fd_ >= 0 && xioctl(fd_, VIDIOC_STREAMOFF, &t) < 0) fail("VIDIOC_STREAMOFF");
  streaming_ = false;
}

bool V4l2Device::dequeue(Buffer& out, int timeout_ms)
{
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0 && errno != EINTR) fail("poll");
  if (r <= 0) return false;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
    if (errno == EAGAIN) return false;
    fail("VIDIOC_DQBUF");
  }
  if (b.index >= buffers_.size()) throw DeviceError(path_ + ": VIDIOC_DQBUF: buffer index out of range");
  out.index = b.index;
  out.data = static_cast<const uint8_t*>(buffers_[b.index].start);
  out.bytes_used = b.bytesused;
  out.timestamp_ns =
      static_cast<uint64_t>(b.timestamp.tv_sec) * 1000000000ull + static_cast<uint64_t>(b.timestamp.tv_usec) * 1000ull;
  out.sequence = b.sequence;
  clock_ = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC ? TimestampClock::Monotonic
                                                                                         : TimestampClock::Unknown;
  return true;
}

}  // namespace naostack::camera
