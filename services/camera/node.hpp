// Node "camera": the robot's two cameras, each image stamped with the kernel capture time on the
// robot clock and carrying the camera matrix of the nearest nao/sensors frame; a camera that cannot
// be opened is retried every retry_s while the other keeps running, and nao/camera_status says per
// camera what it delivered, lost and why it stopped.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "services/camera/camera.hpp"
#include "services/runtime/node.hpp"

namespace naostack::camera {

// One camera's parameters (upper.*, lower.*).
struct CameraParams {
  bool enabled;
  std::string device;  // V4L2 device (or the fake camera's name)
};

// The node's parameters: the capture's (capture_table(), same keys) and the node's own.
struct NodeParams {
  CaptureConfig capture;
  std::string driver;        // v4l2 | fake
  double sensor_max_gap_ms;  // camera matrix from a nao/sensors frame at most this far from the image
  double retry_s;            // reopen a failed camera this often
  double status_period_s;    // nao/camera_status period
  double stall_s;            // open but without a frame this long: not streaming
  int fake_drop_every;       // driver fake: lose every Nth frame; 0: none
  int fake_stall_after;      // driver fake: freeze after this many frames; 0: never
  CameraParams upper, lower;
  geometry::ExtrinsicCalibration calibration;  // calibration.*: this robot's camera and body corrections
};
const runtime::ParamTable<NodeParams>& node_table();

class CameraNode : public runtime::Node {
public:
  explicit CameraNode(runtime::NodeContext& ctx);
  ~CameraNode() override;

protected:
  void on_shutdown() override;

private:
  struct Cam {
    geometry::CameraId id;
    std::string topic;
    std::unique_ptr<CameraDevice> device;
    std::unique_ptr<Capture> capture;
    runtime::Publication<nao::CameraImage>* pub = nullptr;
    std::unique_ptr<nao::CameraImage> image;
    std::thread thread;
    // Written by the camera's thread after every grab, read by the status timer.
    std::mutex state_mu;
    CaptureStats stats;
    bool open = false;           // started, no device error since
    uint64_t last_frame_ns = 0;  // the newest frame (or the opening)
    uint32_t restarts = 0;       // opened after an error (a device that was missing at first, too)
    std::string last_error;      // kept after a recovery: restarts says there was one
    uint64_t frames_at_last_status = 0;
  };
  void run(Cam& c);
  void publish_status();
  void sleep_interruptible(double seconds);

  NodeParams p_;
  const CaptureConfig& capture_cfg_ = p_.capture;
  uint64_t max_gap_ns_ = 0;
  geometry::Intrinsics intrinsics_;
  std::mutex pose_mu_;
  PoseHistory poses_{64};
  std::vector<std::unique_ptr<Cam>> cams_;
  std::vector<std::pair<geometry::CameraId, std::string>> disabled_;  // reported as enabled: false
  runtime::Publication<nao::CameraStatus>* status_pub_ = nullptr;
  nao::CameraStatus status_;
  uint64_t status_ns_ = 0;  // when the last status went out
  uint64_t stall_ns_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace naostack::camera
