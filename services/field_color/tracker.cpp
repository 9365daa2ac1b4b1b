#include "services/field_color/tracker.hpp"

namespace naostack::field_color {

FieldColorTracker::FieldColorTracker(const color::FieldColorParams& p, double boundary_max_age_s)
    : estimator_(p), model_(p), max_age_ns_(static_cast<uint64_t>(boundary_max_age_s * 1e9))
{}

void FieldColorTracker::on_boundary(const std::vector<field_boundary::Point>& hull_image, bool valid,
                                    uint64_t image_stamp_ns)
{
  if (!valid || hull_image.size() < 2) return;
  hull_.assign(hull_image.begin(), hull_image.end());
  hull_ns_ = image_stamp_ns;
}

const color::FieldColor& FieldColorTracker::on_image(const color::YuyvView& img, const geometry::CameraMatrix& cm,
                                                     uint64_t stamp_ns, std::string* why)
{
  const bool below_boundary =
      !hull_.empty() && hull_ns_ + max_age_ns_ >= stamp_ns && stamp_ns + max_age_ns_ >= hull_ns_;
  // Below the boundary, else below the horizon.
  auto first_row = [&](int x) {
    return below_boundary ? field_boundary::first_row_below_hull(hull_, x)
                          : field_boundary::first_row_below_horizon(cm, x, img.height);
  };
  last_ = estimator_.estimate(img, first_row, why);
  model_.add(last_);
  return last_;
}

}  // namespace naostack::field_color
