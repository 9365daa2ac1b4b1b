// field_boundary node: the §3 detector on every upper and lower camera image, one
// nao/field_boundary per image (valid or not), lower-camera boundaries carried into the next upper
// image through odometry, and optionally the green classifier re-calibrated from lower-camera
// images on a thread of its own (the image handler only copies an image, at most once a period,
// and swaps in the new table, so it never waits for it).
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

// The node's parameters: the detector's (params_table()), its green box (green.*) and the
// auto-calibration settings.
struct NodeParams {
  Params detector;
  color::GreenBox green;
  bool auto_calibrate;         // re-derive the green table from lower-camera images
  double calibrate_period_s;   // at most one calibration per period
  double calibrate_min_share;  // the dominant chroma must cover this share of the image below the horizon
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
  uint64_t calibrations() const { return calibrations_.load(); }
  // The auto-calibration thread runs (green.auto_calibrate, not while describing()).
  bool calibration_thread() const { return cal_thread_.joinable(); }

private:
  void on_image(const nao::CameraImage& img);
  void on_odometry(const nao::Odometry& o);
  geometry::Pose2 odometry_at(uint64_t stamp_ns) const;
  void report_bad_image(const nao::CameraImage& img, const std::string& what);
  void calibration_loop();
  void on_shutdown() override;

  NodeParams p_;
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
