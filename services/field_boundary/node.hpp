// field_boundary node: the §3 detector on every upper and lower camera image, one
// nao/field_boundary per image (valid or not), lower-camera boundaries carried into the next upper
// image through odometry. The green classifier of each camera is the configured box until that
// camera's field-colour model (nao/field_color, the field_color node) is confident, then the
// model's table (color::FieldColorClassifiers).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "services/common/color/field_color.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/node.hpp"

namespace naostack::field_boundary {

// The node's parameters: the detector's (params_table()) and its start green box (green.*).
struct NodeParams {
  Params detector;
  color::GreenBox green;
};
const runtime::ParamTable<NodeParams>& node_table();

// Copies a Boundary into the message (at most MAX_BOUNDARY_POINTS points per list).
void to_msg(const Boundary& b, nao::FieldBoundary& m);

class FieldBoundaryNode : public runtime::Node {
public:
  explicit FieldBoundaryNode(runtime::NodeContext& ctx);
  ~FieldBoundaryNode() override;

  uint64_t images() const { return images_; }
  uint64_t bad_images() const { return bad_images_; }
  // Classifier changes made from the field-colour model (both cameras).
  uint64_t classifier_changes() const { return classifiers_.rebuilds(); }
  bool using_model(int camera) const { return classifiers_.using_model(camera); }

private:
  void on_image(const nao::CameraImage& img);
  void on_odometry(const nao::Odometry& o);
  geometry::Pose2 odometry_at(uint64_t stamp_ns) const;
  void report_bad_image(const nao::CameraImage& img, const std::string& what);

  NodeParams p_;
  FieldBoundaryDetector detector_;
  color::FieldColorClassifiers classifiers_;
  LowerCameraMemory lower_memory_;
  runtime::Publication<nao::FieldBoundary>& pub_;
  nao::FieldBoundary msg_;

  // Odometry history, to look up the pose at an image's stamp.
  struct OdoSample {
    uint64_t stamp_ns = 0;
    geometry::Pose2 pose;
  };
  std::array<OdoSample, 128> odo_{};
  size_t odo_next_ = 0;
  size_t odo_count_ = 0;

  uint64_t images_ = 0;
  uint64_t bad_images_ = 0;
};

}  // namespace naostack::field_boundary
