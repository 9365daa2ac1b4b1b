// Camera geometry shared by the detector's units (visual_obstacles.cpp, clustering.cpp,
// stitching.cpp). Internal to the visual_obstacles library: not part of its interface.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "services/common/geometry/geometry.hpp"

namespace naostack::visual_obstacles::detail {

inline Eigen::Vector2d camera_ground(const geometry::CameraMatrix& cm)
{
  return {cm.position().x(), cm.position().y()};
}

// First row whose centre is below the horizon (rows above it never show the ground); 0 when
// the horizon is above the image.
inline int first_ground_row(const geometry::CameraMatrix& cm)
{
  const auto h = geometry::horizon_row(cm);
  if (!h) return 0;
  const double r = std::floor(*h - 0.5) + 1.0;
  if (r <= 0) return 0;
  if (r >= cm.intrinsics.height) return cm.intrinsics.height;
  return static_cast<int>(r);
}

// Height above the ground where the ray through `px` passes the foot point's distance: the
// vertical plane through the foot, facing the camera (§2.2 height check in metres).
inline double height_at_foot(const geometry::CameraMatrix& cm, const Eigen::Vector2d& px, const Eigen::Vector2d& foot)
{
  const Eigen::Vector3d c = cm.position();
  const Eigen::Vector3d r = geometry::pixel_ray(cm, px);
  const Eigen::Vector2d v(foot.x() - c.x(), foot.y() - c.y());
  const double along = r.x() * v.x() + r.y() * v.y();
  if (along <= 1e-9) return 1e9;  // ray points away from the foot's plane: taller than anything
  const double t = v.squaredNorm() / along;
  return c.z() + t * r.z();
}

}  // namespace naostack::visual_obstacles::detail
