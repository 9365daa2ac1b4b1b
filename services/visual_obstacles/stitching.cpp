// §2.2 stitching: a lower-image obstacle cut by the image's top border and too short to pass is
// buffered in robot-relative field coordinates, moved by odometry, and its height check is
// continued in the next upper image.
#include "services/visual_obstacles/visual_obstacles.hpp"

#include <algorithm>
#include <cmath>

#include "services/visual_obstacles/detector_geometry.hpp"

namespace naostack::visual_obstacles {

// §2.2 stitching, lower image: obstacles cut by the top border and too short are buffered in
// robot-relative field coordinates with the odometry pose they were seen at.
void Detector::buffer_stitch_candidates(const geometry::Pose2& odometry, uint64_t stamp_ns)
{
  for (auto& sc : stitch_next_) {
    sc.odometry = odometry;
    sc.stamp_ns = stamp_ns;
  }
  stitch_.swap(stitch_next_);
  stitch_next_.clear();
  r_.stats.buffered = static_cast<int>(stitch_.size());
  // Everything the lower image found (obstacles and stitch candidates) bans hand areas in the
  // next upper image.
  lower_seen_.clear();
  for (const Obstacle& o : r_.obstacles) {
    if (lower_seen_.size() >= lower_seen_.capacity()) break;
    StitchCandidate sc;
    sc.foot_robot = o.foot_field;
    sc.foot_image = o.foot_image;
    sc.visible_height_m = o.height_m;
    sc.width_m = o.width_m;
    sc.odometry = odometry;
    sc.stamp_ns = stamp_ns;
    lower_seen_.push_back(sc);
  }
  for (const StitchCandidate& sc : stitch_)
    if (lower_seen_.size() < lower_seen_.capacity()) lower_seen_.push_back(sc);
}

// §2.2 stitching, upper image: buffered points moved by odometry, projected back, and the height
// check continued from where the lower image's top border cut it.
void Detector::stitch(const color::YuyvView& img, const geometry::CameraMatrix& cm, double /*horizon*/,
                      const geometry::Pose2& odometry, uint64_t stamp_ns)
{
  const int stop = detail::first_ground_row(cm);
  const int h = img.height, w = img.width;
  const size_t own = r_.obstacles.size();  // the upper image's own obstacles
  for (const StitchCandidate& sc : stitch_) {
    const double age_s = std::abs(static_cast<double>(static_cast<int64_t>(stamp_ns - sc.stamp_ns))) * 1e-9;
    if (age_s > p_.stitch_max_age_s) continue;
    ++r_.stats.stitch_tried;
    const Eigen::Vector2d foot = odometry.to_robot(sc.odometry.to_field(sc.foot_robot));
    // The upper image found this robot itself (its feet at the bottom border, partly cut): the
    // foot point is in the lower image (§2.2), so the stitched obstacle replaces the upper's.
    // When an earlier candidate already replaced it (two candidates of one robot, e.g. its legs
    // more than cluster_distance_m apart), this one joins it instead of becoming a second.
    int same = -1;
    double same_d = p_.stitch_merge_distance_m;
    for (size_t i = 0; i < own; ++i) {
      const double d = (r_.obstacles[i].foot_field - foot).norm();
      if (d <= same_d) {
        same = static_cast<int>(i);
        same_d = d;
      }
    }
    if (same >= 0) {
      Obstacle& o = r_.obstacles[static_cast<size_t>(same)];
      o.width_m = std::max(o.width_m, sc.width_m);
      o.height_m = std::max(o.height_m, sc.visible_height_m);
      o.spots += sc.spots;
      if (!o.stitched) {
        o.foot_image = sc.foot_image;
        o.center_image = sc.foot_image;
        o.foot_field = foot;
        o.camera = 1;
        o.stitched = true;
        ++r_.stats.stitched;
      }
      continue;
    }
    const auto pc = geometry::field_to_image(cm, Eigen::Vector3d(foot.x(), foot.y(), sc.visible_height_m));
    if (!pc) continue;
    // Columns across the middle of the obstacle's width.
    const Eigen::Vector2d v = foot - detail::camera_ground(cm);
    if (v.norm() < 1e-6) continue;
    const Eigen::Vector2d lateral = Eigen::Vector2d(-v.y(), v.x()).normalized() * (sc.width_m * 0.3);
    const auto pl = geometry::field_to_image(cm, Eigen::Vector3d(foot.x() + lateral.x(), foot.y() + lateral.y(),
                                                                 sc.visible_height_m));
    const double half = pl ? std::abs(pl->x() - pc->x()) : 0.0;
    const int start = std::min(h - 1, static_cast<int>(std::floor(pc->y())));
    if (start < stop) continue;
    double best = sc.visible_height_m;
    const int step = p_.column_spacing_px;
    const int patch = green_patch(1);
    auto continue_at = [&](int x, int from) {
      bool border = false;
      const int top = scan_up(img, x, from + 1, stop, patch, border);
      if (top > from) return;  // green right away: the obstacle ended in between
      best = std::max(best, detail::height_at_foot(cm, {x + 0.5, static_cast<double>(top)}, foot));
    };
    bool inside = false;
    for (double du = -half; du <= half + 1e-9; du += step) {
      const int x = static_cast<int>(std::floor(pc->x() + du));
      if (x < 0 || x >= w) continue;
      inside = true;
      continue_at(x, start);
      if (half < 1) break;
    }
    // The middle of the obstacle is beside the upper image: close by at the side, the lower
    // image's top corners look further sideways than the upper image's bottom corners. Where the
    // obstacle's sides seen in the lower image reach into the upper image, continue there.
    if (!inside && sc.sides_valid) {
      const Eigen::Vector2d s0 = odometry.to_robot(sc.odometry.to_field(sc.side_robot[0]));
      const Eigen::Vector2d s1 = odometry.to_robot(sc.odometry.to_field(sc.side_robot[1]));
      const auto p0 = geometry::field_to_image(cm, Eigen::Vector3d(s0.x(), s0.y(), sc.visible_height_m));
      const auto p1 = geometry::field_to_image(cm, Eigen::Vector3d(s1.x(), s1.y(), sc.visible_height_m));
      if (p0 && p1 && std::abs(p1->x() - p0->x()) > 1e-6) {
        const int x_lo = std::max(0, static_cast<int>(std::ceil(std::min(p0->x(), p1->x()))));
        const int x_hi = std::min(w - 1, static_cast<int>(std::floor(std::max(p0->x(), p1->x()))));
        for (int x = x_lo; x <= x_hi; x += step) {
          const double row = p0->y() + (p1->y() - p0->y()) * (x + 0.5 - p0->x()) / (p1->x() - p0->x());
          const int from = std::min(h - 1, static_cast<int>(std::floor(row)));
          if (from >= stop) continue_at(x, from);
        }
      }
    }
    if (best < p_.min_height_m) continue;
    Obstacle o;
    o.foot_image = sc.foot_image;
    o.foot_field = foot;
    o.center_image = sc.foot_image;
    o.width_m = sc.width_m;
    o.height_m = best;
    o.camera = 1;
    o.stitched = true;
    o.spots = sc.spots;
    if (add_obstacle(o)) ++r_.stats.stitched;
  }
  stitch_.clear();
}

}  // namespace naostack::visual_obstacles
