#include "services/camera/fake_device.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

#include <time.h>

#include "services/runtime/clock.hpp"

namespace naostack::camera {

void FakeDevice::check_open(const char* op) const
{
  if (!open_) throw DeviceError(name_ + ": " + op + ": device not open");
}

void FakeDevice::open()
{
  if (opt_.fail_open) throw DeviceError(name_ + ": open: No such file or directory");
  open_ = true;
}

void FakeDevice::close()
{
  streaming_ = false;
  open_ = false;
  buffers_.clear();
  queued_.clear();
  held_.clear();
}

Format FakeDevice::set_format(const Format& want)
{
  check_open("VIDIOC_S_FMT");
  if (streaming_) throw DeviceError(name_ + ": VIDIOC_S_FMT: Device or resource busy");
  // Like drivers: an unsupported format becomes the first supported one, a size the nearest.
  Format f = want;
  if (std::find(opt_.formats.begin(), opt_.formats.end(), want.pixel_format) == opt_.formats.end())
    f.pixel_format = opt_.formats.front();
  auto best = opt_.sizes.front();
  for (const auto& s : opt_.sizes)
    if (std::abs(static_cast<int64_t>(s.first) - want.width) + std::abs(static_cast<int64_t>(s.second) - want.height) <
        std::abs(static_cast<int64_t>(best.first) - want.width) +
            std::abs(static_cast<int64_t>(best.second) - want.height))
      best = s;
  f.width = best.first;
  f.height = best.second;
  f.bytes_per_line = f.width * 2;
  f.size_image = f.bytes_per_line * f.height;
  format_ = f;
  return f;
}

double FakeDevice::set_frame_rate(double fps)
{
  check_open("VIDIOC_S_PARM");
  fps_ = std::min(fps, opt_.max_fps);
  return fps_;
}

void FakeDevice::set_control(Control c, int32_t value)
{
  check_open("VIDIOC_S_CTRL");
  if (opt_.missing_controls.count(c))
    throw DeviceError(name_ + ": VIDIOC_S_CTRL " + control_name(c) + " = " + std::to_string(value) +
                      ": Invalid argument");
  controls_[c] = value;
}

size_t FakeDevice::request_buffers(size_t count)
{
  check_open("VIDIOC_REQBUFS");
  if (streaming_) throw DeviceError(name_ + ": VIDIOC_REQBUFS: Device or resource busy");
  const size_t n = std::min(count, opt_.max_buffers);
  buffers_.assign(n, std::vector<uint8_t>(format_.size_image));
  queued_.clear();
  held_.clear();
  for (uint32_t i = 0; i < n; ++i) held_.insert(i);  // after REQBUFS the application owns them
  return n;
}

void FakeDevice::queue(uint32_t index)
{
  check_open("VIDIOC_QBUF");
  if (index >= buffers_.size())
    throw DeviceError(name_ + ": VIDIOC_QBUF: Invalid argument (index " + std::to_string(index) + ")");
  if (!held_.count(index))
    throw DeviceError(name_ + ": VIDIOC_QBUF: Invalid argument (buffer " + std::to_string(index) + " already queued)");
  held_.erase(index);
  queued_.push_back(index);
}

void FakeDevice::start()
{
  check_open("VIDIOC_STREAMON");
  if (buffers_.empty()) throw DeviceError(name_ + ": VIDIOC_STREAMON: Invalid argument (no buffers)");
  streaming_ = true;
  start_ns_ = runtime::now_ns();
  sequence_ = 0;
  delivered_ = 0;
}

void FakeDevice::stop()
{
  streaming_ = false;
  for (uint32_t i : queued_) held_.insert(i);
  queued_.clear();
}

bool FakeDevice::dequeue(Buffer& out, int timeout_ms)
{
  check_open("VIDIOC_DQBUF");
  if (!streaming_) throw DeviceError(name_ + ": VIDIOC_DQBUF: Invalid argument (not streaming)");
  auto dropped = [this](uint32_t seq) {
    return opt_.drop_sequences.count(seq) || (opt_.drop_every && seq % opt_.drop_every == opt_.drop_every - 1);
  };
  while (dropped(sequence_)) ++sequence_;
  if (opt_.stall_after && delivered_ >= opt_.stall_after) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));  // VIDIOC_DQBUF's poll times out
    return false;
  }
  const uint64_t period = static_cast<uint64_t>(1e9 / fps_);
  const uint64_t due = start_ns_ + static_cast<uint64_t>(sequence_) * period;
  if (queued_.empty()) {
    // Starved: a real driver fills nothing while the application holds every buffer.
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 5)));
    return false;
  }
  if (opt_.paced) {
    const uint64_t now = runtime::now_ns();
    if (due > now) {
      if (due - now > static_cast<uint64_t>(timeout_ms) * 1000000ull) {
        std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
        return false;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    }
  }
  const uint32_t idx = queued_.front();
  queued_.pop_front();
  held_.insert(idx);
  auto& b = buffers_[idx];
  // Test pattern: vertical colour bars moving one pixel pair per frame; sequence in bytes 0-3.
  const uint32_t w = format_.width;
  for (uint32_t y = 0; y < format_.height; ++y) {
    uint8_t* row = b.data() + static_cast<size_t>(y) * format_.bytes_per_line;
    for (uint32_t x = 0; x < w; x += 2) {
      const uint32_t bar = ((x / 2 + sequence_) / 40) % 8;
      row[x * 2 + 0] = static_cast<uint8_t>(40 + bar * 25);
      row[x * 2 + 1] = static_cast<uint8_t>(bar & 1 ? 90 : 160);
      row[x * 2 + 2] = static_cast<uint8_t>(40 + bar * 25);
      row[x * 2 + 3] = static_cast<uint8_t>(bar & 2 ? 90 : 160);
    }
  }
  std::memcpy(b.data(), &sequence_, sizeof(sequence_));
  out.index = idx;
  out.data = b.data();
  out.bytes_used = (opt_.short_frame_every && (sequence_ + 1) % opt_.short_frame_every == 0) ? b.size() / 2 : b.size();
  const uint64_t stamp = runtime::now_ns();  // drivers stamp when the frame is captured
  out.timestamp_ns = static_cast<uint64_t>(static_cast<int64_t>(stamp) + opt_.clock_offset_ns);
  out.sequence = sequence_++;
  ++delivered_;
  return true;
}

}  // namespace naostack::camera
