// Node "camera": the robot's two cameras. Inputs: nao/sensors (joint and torso angles, for the
// camera matrix). Outputs: nao/camera/upper, nao/camera/lower (nao::CameraImage, image profile),
// 640x480 YUYV at 30 Hz each, stamped with the kernel capture time on the robot clock and carrying
// the camera matrix of the nearest sensor frame. Parameters: config/camera.yaml. A camera that
// cannot be opened is retried every retry_s with a clear message; the other keeps running.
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
  };
  void run(Cam& c);
  void sleep_interruptible(double seconds);

  CaptureConfig capture_cfg_;
  double retry_s_ = 1.0;
  uint64_t max_gap_ns_ = 0;
  geometry::Intrinsics intrinsics_;
  std::mutex pose_mu_;
  PoseHistory poses_{64};
  std::vector<std::unique_ptr<Cam>> cams_;
  std::atomic<bool> stop_{false};
};

}  // namespace naostack::camera
