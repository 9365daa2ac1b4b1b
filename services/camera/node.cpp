#include "services/camera/node.hpp"

#include <cstring>

#include "services/camera/fake_device.hpp"
#include "services/common/geometry/calibration_table.hpp"
#include "services/camera/v4l2_device.hpp"

namespace naostack::camera {

const runtime::ParamTable<NodeParams>& node_table()
{
  using runtime::at_least;
  using runtime::in;
  static const auto camera =
      runtime::ParamTable<CameraParams>()
          .flag("enabled", &CameraParams::enabled, "capture this camera (false: reported as disabled)")
          .text("device", &CameraParams::device, {}, "V4L2 device (NAO V6: /dev/video0 upper, /dev/video1 lower)",
                true);
  auto only_fake = [](const char* what) {
    return [what](int v, const std::string& driver) -> std::string {
      return v == 0 || driver == "fake" ? "" : std::string("only with driver fake") + what;
    };
  };
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::capture, capture_table())
          .text("driver", &NodeParams::driver, {"v4l2", "fake"},
                "v4l2, or fake: a paced test-pattern camera, for machines without one")
          .number("sensor_max_gap_ms", &NodeParams::sensor_max_gap_ms, at_least(0), "ms",
                  "camera matrix from a nao/sensors frame at most this far from the image")
          .number("retry_s", &NodeParams::retry_s, runtime::above(0), "s", "reopen a failed camera this often")
          // Health takes a camera status older than its status_timeout_s (3 s) as the node gone,
          // and keeps 120 statuses for its drop window (10 s).
          .number("status_period_s", &NodeParams::status_period_s, in(0.1, 1.5), "s",
                  "nao/camera_status period (health's timeout is 3 s)")
          .number("stall_s", &NodeParams::stall_s, in(0.1, 10), "s",
                  "a camera open but without a frame this long is not streaming (health: camera)")
          .number("fake_drop_every", &NodeParams::fake_drop_every, at_least(0), "frames",
                  "driver fake only: lose every Nth frame in the driver (fault injection); 0: none")
          .number("fake_stall_after", &NodeParams::fake_stall_after, at_least(0), "frames",
                  "driver fake only: freeze after this many frames, open but silent (fault injection); 0: never")
          .nested("upper.", &NodeParams::upper, camera)
          .nested("lower.", &NodeParams::lower, camera)
          .nested("calibration.", &NodeParams::calibration, geometry::calibration_table())
          .rule("width",
                [](const NodeParams& p) {
                  return static_cast<size_t>(p.capture.width) * p.capture.height * 2 == nao::IMAGE_BYTES
                             ? ""
                             : "width x height x 2 must be nao::IMAGE_BYTES (640x480 YUYV)";
                })
          .rule("fake_drop_every",
                [only_fake](const NodeParams& p) {
                  if (p.fake_drop_every == 1) return std::string("must be 0 (no drops) or at least 2");
                  return only_fake(" (a V4L2 driver loses frames by itself)")(p.fake_drop_every, p.driver);
                })
          .rule("fake_stall_after",
                [only_fake](const NodeParams& p) { return only_fake("")(p.fake_stall_after, p.driver); });
  return t;
}

CameraNode::CameraNode(runtime::NodeContext& ctx) : Node(ctx), p_(declare(node_table()))
{
  max_gap_ns_ = static_cast<uint64_t>(p_.sensor_max_gap_ms * 1e6);
  stall_ns_ = static_cast<uint64_t>(p_.stall_s * 1e9);
  intrinsics_ =
      geometry::Intrinsics::nao_v6(static_cast<int>(capture_cfg_.width), static_cast<int>(capture_cfg_.height));

  subscribe(topics::sensors, [this](const nao::SensorFrame& s) {
    PoseSample p;
    p.stamp_ns = s.header().stamp_ns();
    for (size_t i = 0; i < p.joints.size(); ++i) p.joints[i] = s.position_rad()[i];
    p.torso_angle_x = s.angles_rad()[0];
    p.torso_angle_y = s.angles_rad()[1];
    std::lock_guard lock(pose_mu_);
    poses_.add(p);
  });

  for (const geometry::CameraId id : {geometry::CameraId::Upper, geometry::CameraId::Lower}) {
    const bool upper = id == geometry::CameraId::Upper;
    const CameraParams& cp = upper ? p_.upper : p_.lower;
    const auto& topic = upper ? topics::camera_upper : topics::camera_lower;
    if (!cp.enabled) {
      disabled_.emplace_back(id, cp.device);
      continue;
    }
    auto c = std::make_unique<Cam>();
    c->id = id;
    c->topic = topic.name;
    c->pub = &publish(topic);
    if (describing()) continue;  // no device, no capture thread
    if (p_.driver == "v4l2") {
      c->device = std::make_unique<V4l2Device>(cp.device);
    } else {
      FakeDeviceOptions fo;
      fo.paced = true;
      fo.drop_every = static_cast<uint32_t>(p_.fake_drop_every);
      fo.stall_after = static_cast<uint32_t>(p_.fake_stall_after);
      c->device = std::make_unique<FakeDevice>(cp.device, fo);
    }
    c->capture = std::make_unique<Capture>(*c->device, capture_cfg_);
    c->image = std::make_unique<nao::CameraImage>();
    cams_.push_back(std::move(c));
  }
  status_pub_ = &publish(topics::camera_status);
  for (auto& c : cams_) c->thread = std::thread([this, cp = c.get()] { run(*cp); });
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(p_.status_period_s * 1e9)), [this] { publish_status(); },
      "nao/camera_status: frames, drops, restarts and the last error per camera");
}

void CameraNode::publish_status()
{
  const uint64_t now = runtime::now_ns();
  const double elapsed_s = status_ns_ ? static_cast<double>(now - status_ns_) * 1e-9 : p_.status_period_s;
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
    // Said once per change (the retry repeats it every retry_s).
    if (e != last_error) {
      diag(runtime::Severity::error, c.topic + ": error",
           c.topic + ": " + e + " (retrying every " + runtime::Limits::show(p_.retry_s) + " s)");
    }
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
        diag(runtime::Severity::info, c.topic + ": streaming",
             c.topic + ": streaming " + c.device->name() + " YUYV " + std::to_string(capture_cfg_.width) + "x" +
                 std::to_string(capture_cfg_.height) + " at " + runtime::Limits::show(c.capture->frame_rate()) +
                 " Hz, " + std::to_string(c.capture->buffers()) + " buffers");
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
        cm = image_camera_matrix(poses_, f.stamp_ns, max_gap_ns_, c.id, intrinsics_, p_.calibration);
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
      sleep_interruptible(p_.retry_s);
    }
  }
  try {
    c.capture->stop();
  } catch (const DeviceError& e) {
    diag(runtime::Severity::error, c.topic + ": stop", c.topic + ": " + e.what());
  }
}

}  // namespace naostack::camera
