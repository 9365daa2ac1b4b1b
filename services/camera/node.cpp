#include "services/camera/node.hpp"

#include <cstring>
#include <iostream>

#include "services/camera/fake_device.hpp"
#include "services/camera/v4l2_device.hpp"

namespace naostack::camera {

CameraNode::CameraNode(runtime::NodeContext& ctx) : Node(ctx)
{
  const std::string driver = param<std::string>("driver");
  capture_cfg_.width = static_cast<uint32_t>(param<int>("width"));
  capture_cfg_.height = static_cast<uint32_t>(param<int>("height"));
  capture_cfg_.fps = param<double>("fps");
  capture_cfg_.buffers = static_cast<size_t>(param<int>("buffers"));
  capture_cfg_.timestamp_offset_ns = static_cast<int64_t>(param<double>("timestamp_offset_ms") * 1e6);
  max_gap_ns_ = static_cast<uint64_t>(param<double>("sensor_max_gap_ms") * 1e6);
  retry_s_ = param<double>("retry_s");
  status_period_s_ = param<double>("status_period_s");
  stall_ns_ = static_cast<uint64_t>(param<double>("stall_s") * 1e9);
  const int fake_drop_every = param<int>("fake_drop_every");
  const int fake_stall_after = param<int>("fake_stall_after");
  // Manual exposure and white balance need the automatic modes off first (V4L2 order).
  capture_cfg_.controls = {{Control::AutoExposure, param<int>("controls.auto_exposure")},
                           {Control::Exposure, param<int>("controls.exposure")},
                           {Control::Gain, param<int>("controls.gain")},
                           {Control::AutoWhiteBalance, param<int>("controls.auto_white_balance")},
                           {Control::WhiteBalanceTemperature, param<int>("controls.white_balance_temperature")}};
  const std::string origin = params().origin();
  if (static_cast<size_t>(capture_cfg_.width) * capture_cfg_.height * 2 != nao::IMAGE_BYTES)
    throw runtime::ParamError(origin, "width", "width x height x 2 must be nao::IMAGE_BYTES (640x480 YUYV)");
  if (capture_cfg_.fps <= 0 || capture_cfg_.fps > 60) throw runtime::ParamError(origin, "fps", "must be in (0, 60]");
  if (capture_cfg_.buffers < 2 || capture_cfg_.buffers > 32)
    throw runtime::ParamError(origin, "buffers", "must be 2..32");
  if (retry_s_ <= 0) throw runtime::ParamError(origin, "retry_s", "must be > 0");
  // Health takes a camera status older than its status_timeout_s (3 s) as the node gone, and keeps
  // 120 statuses for its drop window (10 s).
  if (!(status_period_s_ >= 0.1 && status_period_s_ <= 1.5))
    throw runtime::ParamError(origin, "status_period_s", "must be in [0.1, 1.5] s (health's timeout is 3 s)");
  if (!(stall_ns_ >= 100'000'000 && stall_ns_ <= 10'000'000'000))
    throw runtime::ParamError(origin, "stall_s", "must be in [0.1, 10] s");
  if (fake_drop_every < 0 || fake_drop_every == 1)
    throw runtime::ParamError(origin, "fake_drop_every", "must be 0 (no drops) or at least 2");
  if (fake_stall_after < 0) throw runtime::ParamError(origin, "fake_stall_after", "must be >= 0 (0: never)");
  if (fake_stall_after != 0 && driver != "fake")
    throw runtime::ParamError(origin, "fake_stall_after", "only with driver fake");
  if (fake_drop_every != 0 && driver != "fake")
    throw runtime::ParamError(origin, "fake_drop_every",
                              "only with driver fake (a V4L2 driver loses frames by itself)");
  if (driver != "v4l2" && driver != "fake") throw runtime::ParamError(origin, "driver", "must be v4l2 or fake");
  intrinsics_ =
      geometry::Intrinsics::nao_v6(static_cast<int>(capture_cfg_.width), static_cast<int>(capture_cfg_.height));

  subscribe<nao::SensorFrame>(topics::sensors, [this](const nao::SensorFrame& s) {
    PoseSample p;
    p.stamp_ns = s.header().stamp_ns();
    for (size_t i = 0; i < p.joints.size(); ++i) p.joints[i] = s.position_rad()[i];
    p.torso_angle_x = s.angles_rad()[0];
    p.torso_angle_y = s.angles_rad()[1];
    std::lock_guard lock(pose_mu_);
    poses_.add(p);
  });

  for (const char* which : {"upper", "lower"}) {
    const std::string base = std::string(which);
    const bool enabled = param<bool>(base + ".enabled");
    const std::string path = param<std::string>(base + ".device");
    const geometry::CameraId id = base == "upper" ? geometry::CameraId::Upper : geometry::CameraId::Lower;
    if (!enabled) {
      disabled_.emplace_back(id, path);
      continue;
    }
    auto c = std::make_unique<Cam>();
    c->id = id;
    c->topic = base == "upper" ? topics::camera_upper : topics::camera_lower;
    if (driver == "v4l2") {
      c->device = std::make_unique<V4l2Device>(path);
    } else {
      FakeDeviceOptions fo;
      fo.paced = true;
      fo.drop_every = static_cast<uint32_t>(fake_drop_every);
      fo.stall_after = static_cast<uint32_t>(fake_stall_after);
      c->device = std::make_unique<FakeDevice>(path, fo);
    }
    c->capture = std::make_unique<Capture>(*c->device, capture_cfg_);
    c->pub = &publish<nao::CameraImage>(c->topic);
    c->image = std::make_unique<nao::CameraImage>();
    cams_.push_back(std::move(c));
  }
  status_pub_ = &publish<nao::CameraStatus>(topics::camera_status);
  for (auto& c : cams_) c->thread = std::thread([this, cp = c.get()] { run(*cp); });
  every(std::chrono::nanoseconds(static_cast<int64_t>(status_period_s_ * 1e9)), [this] { publish_status(); });
}

void CameraNode::publish_status()
{
  const uint64_t now = runtime::now_ns();
  const double elapsed_s = status_ns_ ? static_cast<double>(now - status_ns_) * 1e-9 : status_period_s_;
  status_ns_ = now;
  auto& cams = status_.cameras();
  cams.clear();
  for (auto& c : cams_) {
    nao::CameraState st;
    {
      std::lock_guard lock(c->state_mu);
      // Open is not enough: a camera that stopped delivering (timeouts only) is not streaming.
      st.streaming(c->open && now - c->last_frame_ns <= stall_ns_);
      st.frames(c->stats.frames);
      st.dropped(c->stats.dropped);
      st.short_frames(c->stats.short_frames);
      st.timeouts(c->stats.timeouts);
      st.bad_timestamps(c->stats.bad_timestamps);
      st.restarts(c->restarts);
      st.last_error(c->last_error.substr(0, 128).c_str());
    }
    st.camera(static_cast<uint8_t>(c->id));
    st.enabled(true);
    st.rate_hz(static_cast<float>(static_cast<double>(st.frames() - c->frames_at_last_status) / elapsed_s));
    c->frames_at_last_status = st.frames();
    st.device(c->device->name().substr(0, 64).c_str());
    cams.push_back(st);
  }
  for (const auto& [id, path] : disabled_) {
    nao::CameraState st;
    st.camera(static_cast<uint8_t>(id));
    st.enabled(false);
    st.device(path.substr(0, 64).c_str());
    cams.push_back(st);
  }
  status_pub_->publish(status_);
}

CameraNode::~CameraNode()
{
  on_shutdown();
}

void CameraNode::on_shutdown()
{
  stop_ = true;
  for (auto& c : cams_)
    if (c->thread.joinable()) c->thread.join();
}

void CameraNode::sleep_interruptible(double seconds)
{
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop_ && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void CameraNode::run(Cam& c)
{
  std::string last_error;
  bool failed_before = false;  // the next start is a restart
  auto report = [&](const std::string& e) {
    if (e != last_error) std::cerr << "camera " << c.topic << ": " << e << " (retrying every " << retry_s_ << " s)\n";
    last_error = e;
    std::lock_guard lock(c.state_mu);
    c.open = false;
    c.last_error = e;
    c.stats = c.capture->stats();
  };
  nao::CameraImage& img = *c.image;
  img.camera(static_cast<uint32_t>(c.id));
  img.width(capture_cfg_.width);
  img.height(capture_cfg_.height);
  const size_t row_bytes = static_cast<size_t>(capture_cfg_.width) * 2;
  while (!stop_) {
    try {
      if (!c.capture->running()) {
        c.capture->start();
        std::cerr << "camera " << c.topic << ": streaming " << c.device->name() << " YUYV " << capture_cfg_.width << "x"
                  << capture_cfg_.height << " at " << c.capture->frame_rate() << " Hz, " << c.capture->buffers()
                  << " buffers\n";
        last_error.clear();
        std::lock_guard lock(c.state_mu);
        c.open = true;
        c.last_frame_ns = runtime::now_ns();  // a stall counts from the opening
        if (failed_before) ++c.restarts;
      }
      Frame f;
      const bool got = c.capture->grab(f, 200);
      {
        std::lock_guard lock(c.state_mu);
        c.stats = c.capture->stats();
        if (got) c.last_frame_ns = runtime::now_ns();
      }
      if (!got) continue;
      // Copy out and give the buffer back at once so the driver always has buffers to fill.
      const size_t stride = c.capture->format().bytes_per_line;
      for (uint32_t y = 0; y < capture_cfg_.height; ++y)
        std::memcpy(img.data().data() + y * row_bytes, f.data + y * stride, row_bytes);
      c.capture->release(f);
      img.header().stamp_ns(f.stamp_ns);
      img.driver_sequence(f.sequence);
      geometry::CameraMatrix cm;
      {
        std::lock_guard lock(pose_mu_);
        cm = image_camera_matrix(poses_, f.stamp_ns, max_gap_ns_, c.id, intrinsics_);
      }
      geometry::to_msg(cm, img.camera_matrix());
      c.pub->publish(img);
    } catch (const DeviceError& e) {
      failed_before = true;
      report(e.what());
      try {
        c.capture->stop();
      } catch (const DeviceError&) {
      }
      sleep_interruptible(retry_s_);
    }
  }
  try {
    c.capture->stop();
  } catch (const DeviceError& e) {
    std::cerr << "camera " << c.topic << ": " << e.what() << "\n";
  }
}

}  // namespace naostack::camera
