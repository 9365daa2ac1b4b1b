// The field-colour model of one camera as the field_color node keeps it, without DDS: each image
// gives an estimate from the region below the camera's last valid field boundary (a few rows of
// margin; when that boundary is older than boundary_max_age_s, below the horizon), folded into
// the camera's FieldColorModel. The node and the evaluation tools use it alike.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "services/common/color/field_color.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/field_boundary/field_boundary.hpp"

namespace naostack::field_color {

class FieldColorTracker {
public:
  FieldColorTracker(const color::FieldColorParams& p, double boundary_max_age_s);

  // The camera's boundary of an image (image pixels, left to right); only a valid one is kept.
  void on_boundary(const std::vector<field_boundary::Point>& hull_image, bool valid, uint64_t image_stamp_ns);
  // One estimate from this image, folded into the model; returns the estimate (why: no field).
  const color::FieldColor& on_image(const color::YuyvView& img, const geometry::CameraMatrix& cm, uint64_t stamp_ns,
                                    std::string* why = nullptr);

  const color::FieldColorModel& model() const { return model_; }
  const color::FieldColor& last_estimate() const { return last_; }

private:
  color::FieldColorEstimator estimator_;
  color::FieldColorModel model_;
  uint64_t max_age_ns_;
  std::vector<field_boundary::Point> hull_;
  uint64_t hull_ns_ = 0;
  color::FieldColor last_;
};

}  // namespace naostack::field_color
