// visual_obstacles node: the obstacles of paper §2.2 in each camera image, detected below that
// image's field boundary (or without it after boundary.wait_ms), lower-image obstacles moved by
// odometry and stitched into the next upper image, published one message per processed image.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "services/common/color/field_color.hpp"
#include "services/runtime/node.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles {

// The node's parameters: the detector's (params_table(), same keys) and the node's own.
struct NodeParams {
  Params detector;
  color::GreenBox green;  // the start value of the field colour (green.*)
  int wait_ms;            // an image waits this long for its field boundary
};
const runtime::ParamTable<NodeParams>& node_table();

class VisualObstaclesNode : public runtime::Node {
public:
  explicit VisualObstaclesNode(runtime::NodeContext& ctx);

  uint64_t processed() const { return processed_; }
  uint64_t without_boundary() const { return without_boundary_; }
  // Images whose boundary said "no field": no obstacles searched.
  uint64_t without_field() const { return without_field_; }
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
  // A rejected input or a failed image: counted, and said under `key` (diag()).
  void reject(std::string_view key, const std::function<std::string()>& what);

  NodeParams p_;
  Detector detector_;
  color::FieldColorClassifiers classifiers_;  // per camera: the green box until the field-colour model is confident
  uint64_t wait_ns_;
  runtime::Publication<nao::VisualObstacles>& pub_;
  std::array<Slot, 2> slots_;
  std::array<OdoSample, 128> odo_{};  // ~1.5 s at 83 Hz
  size_t odo_next_ = 0, odo_count_ = 0;
  std::unique_ptr<nao::VisualObstacles> out_ = std::make_unique<nao::VisualObstacles>();
  std::vector<float> boundary_rows_;
  std::vector<Eigen::Vector2f> hull_;
  uint64_t processed_ = 0, without_boundary_ = 0, without_field_ = 0, rejected_ = 0;
};

}  // namespace naostack::visual_obstacles
