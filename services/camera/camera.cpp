#include "services/camera/camera.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

namespace naostack::camera {

namespace {
uint64_t clock_ns(clockid_t id)
{
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}
uint64_t absdiff(uint64_t a, uint64_t b)
{
  return a > b ? a - b : b - a;
}
}  // namespace

std::vector<std::pair<Control, int32_t>> Controls::list() const
{
  return {{Control::AutoExposure, auto_exposure},
          {Control::Exposure, exposure},
          {Control::Gain, gain},
          {Control::AutoWhiteBalance, auto_white_balance},
          {Control::WhiteBalanceTemperature, white_balance_temperature}};
}

const runtime::ParamTable<CaptureConfig>& capture_table()
{
  using runtime::any_number;
  using runtime::at_least;
  static const auto controls =
      runtime::ParamTable<Controls>()
          .number(
              "auto_exposure", &Controls::auto_exposure, any_number(), "",
              "V4L2 exposure mode; 1 (manual): fixed exposure, so field colours stay stable for the green classifier")
          .number("exposure", &Controls::exposure, any_number(), "100 us",
                  "exposure time (100: 10 ms, short enough against motion blur)")
          .number("gain", &Controls::gain, any_number(), "", "sensor gain")
          .number("auto_white_balance", &Controls::auto_white_balance, any_number(), "",
                  "automatic white balance; 0: off, white balance from white_balance_temperature")
          .number("white_balance_temperature", &Controls::white_balance_temperature, any_number(), "K",
                  "white balance temperature (hall lighting)");
  static const auto t = runtime::ParamTable<CaptureConfig>()
                            .number("width", &CaptureConfig::width, at_least(1), "px", "image width, YUYV")
                            .number("height", &CaptureConfig::height, at_least(1), "px", "image height")
                            .number("fps", &CaptureConfig::fps, runtime::Limits{0, 60, true, false}, "Hz",
                                    "frame rate asked of the driver (NAO V6 cameras: 30 Hz each, DESIGN §6)")
                            .number("buffers", &CaptureConfig::buffers, runtime::in(2, 32), "buffers",
                                    "mmap buffers per camera; the service holds at most one at a time")
                            .number("timestamp_offset_ms", &CaptureConfig::timestamp_offset_ms, any_number(), "ms",
                                    "added to the kernel capture stamp (e.g. to the exposure midpoint)")
                            .nested("controls.", &CaptureConfig::controls, controls);
  return t;
}

std::string fourcc_name(uint32_t f)
{
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    s[static_cast<size_t>(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

const char* control_name(Control c)
{
  switch (c) {
    case Control::AutoExposure:
      return "auto_exposure";
    case Control::Exposure:
      return "exposure";
    case Control::Gain:
      return "gain";
    case Control::AutoWhiteBalance:
      return "auto_white_balance";
    case Control::WhiteBalanceTemperature:
      return "white_balance_temperature";
  }
  return "?";
}

uint64_t TimestampMapper::map(uint64_t stamp, TimestampClock clock, uint64_t mono_now, uint64_t real_now)
{
  if (clock == TimestampClock::Unknown) {
    // Whichever clock the stamp is close to.
    clock = absdiff(stamp, mono_now) <= absdiff(stamp, real_now) ? TimestampClock::Monotonic : TimestampClock::Realtime;
  }
  int64_t mapped = static_cast<int64_t>(stamp);
  if (clock == TimestampClock::Realtime) mapped += static_cast<int64_t>(mono_now) - static_cast<int64_t>(real_now);
  mapped += offset_;
  // Believable: not after now (1 ms slack for clock reads), not older than max_age.
  if (stamp == 0 || mapped > static_cast<int64_t>(mono_now + 1'000'000) ||
      mapped < static_cast<int64_t>(mono_now) - static_cast<int64_t>(max_age_)) {
    ++rejected_;
    return mono_now;
  }
  return static_cast<uint64_t>(mapped);
}

Capture::~Capture()
{
  try {
    stop();
  } catch (...) {
  }
}

void Capture::start()
{
  if (running_) return;
  dev_.open();
  Format want;
  want.width = cfg_.width;
  want.height = cfg_.height;
  want.pixel_format = kYuyv;
  format_ = dev_.set_format(want);
  if (format_.pixel_format != kYuyv || format_.width != cfg_.width || format_.height != cfg_.height) {
    const Format got = format_;
    dev_.close();
    throw DeviceError(dev_.name() + ": wants YUYV " + std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height) +
                      ", the driver offers " + fourcc_name(got.pixel_format) + " " + std::to_string(got.width) + "x" +
                      std::to_string(got.height));
  }
  if (format_.bytes_per_line < format_.width * 2 || format_.size_image < format_.bytes_per_line * format_.height) {
    dev_.close();
    throw DeviceError(dev_.name() + ": driver reports " + std::to_string(format_.bytes_per_line) + " bytes per line, " +
                      std::to_string(format_.size_image) + " bytes per image: too small for YUYV");
  }
  fps_ = dev_.set_frame_rate(cfg_.fps);
  for (const auto& [c, v] : cfg_.controls.list()) dev_.set_control(c, v);
  buffers_ = dev_.request_buffers(cfg_.buffers);
  if (buffers_ < 2) {
    dev_.close();
    throw DeviceError(dev_.name() + ": driver granted " + std::to_string(buffers_) + " buffers, need at least 2");
  }
  for (uint32_t i = 0; i < buffers_; ++i) dev_.queue(i);
  dev_.start();
  running_ = true;
  have_sequence_ = false;
}

void Capture::stop()
{
  if (!running_) return;
  running_ = false;
  dev_.stop();
  dev_.close();
}

bool Capture::grab(Frame& f, int timeout_ms)
{
  Buffer b;
  if (!dev_.dequeue(b, timeout_ms)) {
    ++stats_.timeouts;
    return false;
  }
  const uint64_t mono = clock_ns(CLOCK_MONOTONIC), real = clock_ns(CLOCK_REALTIME);
  if (have_sequence_ && b.sequence > last_sequence_ + 1) stats_.dropped += b.sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = b.sequence;
  const size_t expected = static_cast<size_t>(format_.bytes_per_line) * format_.height;
  if (b.bytes_used < expected) {
    ++stats_.short_frames;
    dev_.queue(b.index);  // incomplete frame: straight back to the driver
    return false;
  }
  const uint64_t before = mapper_.rejected();
  f.stamp_ns = mapper_.map(b.timestamp_ns, dev_.timestamp_clock(), mono, real);
  stats_.bad_timestamps += mapper_.rejected() - before;
  f.index = b.index;
  f.data = b.data;
  f.bytes = expected;
  f.sequence = b.sequence;
  ++stats_.frames;
  return true;
}

void Capture::release(const Frame& f)
{
  if (running_) dev_.queue(f.index);
}

void PoseHistory::add(const PoseSample& s)
{
  ring_[next_] = s;
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
}

bool PoseHistory::nearest(uint64_t stamp, uint64_t max_gap, PoseSample& out) const
{
  bool found = false;
  uint64_t best = 0;
  for (size_t i = 0; i < count_; ++i) {
    const uint64_t d = absdiff(ring_[i].stamp_ns, stamp);
    if (!found || d < best) found = true, best = d, out = ring_[i];
  }
  return found && best <= max_gap;
}

geometry::CameraMatrix image_camera_matrix(const PoseHistory& h, uint64_t stamp, uint64_t max_gap,
                                           geometry::CameraId cam, const geometry::Intrinsics& intr,
                                           const geometry::ExtrinsicCalibration& calibration)
{
  PoseSample p;
  if (h.nearest(stamp, max_gap, p))
    return geometry::camera_matrix(cam, p.joints, p.torso_angle_x, p.torso_angle_y, calibration, intr);
  geometry::CameraMatrix cm =
      geometry::camera_matrix(cam, geometry::standing_joint_angles(), 0.0, 0.0, calibration, intr);
  cm.valid = false;
  return cm;
}

}  // namespace naostack::camera
