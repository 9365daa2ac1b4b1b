// visual_obstacles node: obstacles seen in the camera images (paper §2.2).
//   inputs:  nao/camera/upper, nao/camera/lower (image), nao/field_boundary (realtime; each image
//            is processed when its boundary arrives, or after boundary.wait_ms without it),
//            nao/odometry (realtime; moves buffered lower-image obstacles for stitching)
//   outputs: nao/visual_obstacles (realtime): one message per processed image, foot point in
//            image and field, width, height, camera, stitched
//   params:  config/visual_obstacles.yaml
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "services/runtime/node.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles {

class VisualObstaclesNode : public runtime::Node {
public:
  explicit VisualObstaclesNode(runtime::NodeContext& ctx);

  uint64_t processed() const { return processed_; }
  uint64_t without_boundary() const { return without_boundary_; }
  uint64_t rejected() const { return rejected_; }

private:
  // The newest image of one camera, waiting for its field boundary (preallocated, 600 KiB).
  struct Slot {
    std::unique_ptr<nao::CameraImage> image = std::make_unique<nao::CameraImage>();
    bool pending = false;
    uint64_t received_ns = 0;
    std::unique_ptr<nao::FieldBoundary> boundary = std::make_unique<nao::FieldBoundary>();
    bool boundary_fresh = false;  // boundary arrived before its image
  };
  struct OdoSample {
    uint64_t stamp_ns = 0;
    geometry::Pose2 pose;
  };

  void on_image(int camera, const nao::CameraImage& m);
  void on_boundary(const nao::FieldBoundary& b);
  void on_odometry(const nao::Odometry& o);
  void tick();
  void process(Slot& s, int camera, const nao::FieldBoundary* boundary);
  geometry::Pose2 odometry_at(uint64_t stamp_ns) const;
  void report(const std::string& what);

  Detector detector_;
  uint64_t wait_ns_;
  runtime::Publication<nao::VisualObstacles>& pub_;
  std::array<Slot, 2> slots_;
  std::array<OdoSample, 128> odo_{};  // ~1.5 s at 83 Hz
  size_t odo_next_ = 0, odo_count_ = 0;
  std::unique_ptr<nao::VisualObstacles> out_ = std::make_unique<nao::VisualObstacles>();
  std::vector<float> boundary_rows_;
  std::vector<Eigen::Vector2f> hull_;
  uint64_t processed_ = 0, without_boundary_ = 0, rejected_ = 0;
  uint64_t last_report_ns_ = 0;
};

}  // namespace naostack::visual_obstacles
