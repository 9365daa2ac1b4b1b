// field_color node (issue 17): the one field-colour model of all perception, per camera. Every
// update_period_s per camera it estimates the carpet's colour from the image below that camera's
// last valid field boundary (else below the horizon), folds it into the camera's model and
// publishes it on nao/field_color with the model's confidence and the share of the camera's
// recent images that got a valid boundary. field_boundary and visual_obstacles make their green
// tables from it (color::FieldColorClassifiers); health and preflight judge its confidence.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "services/field_color/tracker.hpp"
#include "services/runtime/node.hpp"

namespace naostack::field_color {

struct NodeParams {
  color::FieldColorParams model;
  double update_period_s;     // at most one estimate per camera per period
  double boundary_max_age_s;  // the region is below the last valid boundary when younger than this
  double boundary_window_s;   // the valid-boundary share is over this window
};
const runtime::ParamTable<NodeParams>& node_table();

class FieldColorNode : public runtime::Node {
public:
  explicit FieldColorNode(runtime::NodeContext& ctx);
  ~FieldColorNode() override;

  const color::FieldColorModel& model(int camera) const { return cams_[camera == 1 ? 1 : 0].tracker.model(); }

private:
  struct Camera {
    Camera(const color::FieldColorParams& p, double boundary_max_age_s) : tracker(p, boundary_max_age_s) {}
    FieldColorTracker tracker;
    uint64_t last_estimate_ns = 0;
    std::deque<std::pair<uint64_t, bool>> boundaries;  // (stamp, valid) within boundary_window_s
    uint32_t valid_in_window = 0;
    uint64_t image_stamp_ns = 0;
  };

  void on_image(const nao::CameraImage& img);
  void on_boundary(const nao::FieldBoundary& b);
  void publish_model(int camera);

  NodeParams p_;
  std::array<Camera, 2> cams_;
  runtime::Publication<nao::FieldColor>& pub_;
  nao::FieldColor msg_;
  std::vector<field_boundary::Point> hull_;  // a boundary message's hull, reused
  uint64_t bad_images_ = 0;
};

}  // namespace naostack::field_color
