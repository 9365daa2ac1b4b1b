// Node "camera": the robot's two cameras. Inputs: nao/sensors (joint and torso angles, for the
// camera matrix). Outputs: nao/camera/upper, nao/camera/lower (nao::CameraImage, image profile),
// 640x480 YUYV at 30 Hz each, stamped with the kernel capture time on the robot clock and carrying
// the camera matrix of the nearest sensor frame. Parameters: config/camera.yaml. A camera that
// cannot be opened is retried every retry_s with a clear message; the other keeps running.
// nao/camera_status (nao::CameraStatus, logging, every status_period_s): per camera frames,
// driver drops, short frames, timeouts, bad stamps, restarts, rate and the last error.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "services/camera/camera.hpp"
#include "services/runtime/node.hpp"

namespace naostack::camera {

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

  CaptureConfig capture_cfg_;
  double retry_s_ = 1.0;
  uint64_t max_gap_ns_ = 0;
  geometry::Intrinsics intrinsics_;
  std::mutex pose_mu_;
  PoseHistory poses_{64};
  std::vector<std::unique_ptr<Cam>> cams_;
  std::vector<std::pair<geometry::CameraId, std::string>> disabled_;  // reported as enabled: false
  runtime::Publication<nao::CameraStatus>* status_pub_ = nullptr;
  nao::CameraStatus status_;
  double status_period_s_ = 1.0;
  uint64_t status_ns_ = 0;  // when the last status went out
  uint64_t stall_ns_ = 1'000'000'000;
  std::atomic<bool> stop_{false};
};

}  // namespace naostack::camera
