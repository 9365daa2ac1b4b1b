// field_boundary node: the §3 detector on both cameras over DDS.
//   inputs:  nao/camera/upper, nao/camera/lower (nao::CameraImage, profile image)
//            nao/odometry (nao::Odometry, realtime): carries lower-camera boundaries into the
//            next upper image
//   output:  nao/field_boundary (nao::FieldBoundary, realtime), one per image, valid or not
//   params:  config/field_boundary.yaml (detector parameters, green box, auto-calibration)
// Optional auto-calibration of the green classifier runs on a thread of its own from a copy of
// a lower-camera image (the image handler only copies, at most once per period, and swaps in
// the new table), so the image handler never waits for it.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/node.hpp"

namespace naostack::field_boundary {

// Reads the detector parameters from a node's params (keys of config/field_boundary.yaml);
// templated so the eval tool and naostack-perceive read the same file without DDS.
template <class ParamsT> Params read_params(const ParamsT& c)
{
  Params p;
  p.scan_spacing_px = c.template get<int>("scan_spacing_px");
  p.green_reward = c.template get<int>("green_reward");
  p.non_green_penalty = c.template get<int>("non_green_penalty");
  p.far_non_green_penalty = c.template get<int>("far_non_green_penalty");
  p.far_distance_m = c.template get<double>("far_distance_m");
  p.horizon_margin_px = c.template get<int>("horizon_margin_px");
  p.max_hull_iterations = c.template get<int>("max_hull_iterations");
  p.hull_above_px = c.template get<int>("hull_above_px");
  p.hull_below_px = c.template get<int>("hull_below_px");
  p.min_spots = c.template get<int>("min_spots");
  p.lower_min_green_below = c.template get<int>("lower_min_green_below");
  p.use_lower_camera = c.template get<bool>("use_lower_camera");
  p.carry_max_age_s = c.template get<double>("carry_max_age_s");
  p.naive_min_green_run = c.template get<int>("naive_min_green_run");
  return p;
}

// Copies a Boundary into the message (at most MAX_BOUNDARY_POINTS points per list).
void to_msg(const Boundary& b, nao::FieldBoundary& m);

class FieldBoundaryNode : public runtime::Node {
public:
  explicit FieldBoundaryNode(runtime::NodeContext& ctx);
  ~FieldBoundaryNode() override;

  uint64_t images() const { return images_; }
  uint64_t bad_images() const { return bad_images_; }
  uint64_t calibrations() const { return calibrations_.load(); }

private:
  void on_image(const nao::CameraImage& img);
  void on_odometry(const nao::Odometry& o);
  geometry::Pose2 odometry_at(uint64_t stamp_ns) const;
  void report_bad_image(const nao::CameraImage& img, const std::string& what);
  void calibration_loop();
  void on_shutdown() override;

  FieldBoundaryDetector detector_;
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

  // Auto-calibration (green.auto_calibrate).
  bool auto_calibrate_ = false;
  uint64_t calibrate_period_ns_ = 0;
  uint64_t last_calibration_copy_ns_ = 0;
  color::CalibrationParams calibration_;
  std::mutex cal_mu_;
  std::condition_variable cal_cv_;
  bool cal_stop_ = false;
  bool cal_pending_ = false;  // a copied image waits for the worker
  std::vector<uint8_t> cal_image_;
  int cal_width_ = 0, cal_height_ = 0, cal_row_begin_ = 0;
  std::shared_ptr<const color::GreenClassifier> cal_result_;  // newest table, picked up by on_image
  std::atomic<bool> cal_ready_{false};
  std::atomic<uint64_t> calibrations_{0};
  std::string last_cal_error_;
  std::thread cal_thread_;
};

}  // namespace naostack::field_boundary
