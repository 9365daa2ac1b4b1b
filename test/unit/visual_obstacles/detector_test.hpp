// What the visual obstacle unit tests share: the detector's parameters and green classifier as
// the robot runs them (config/visual_obstacles.yaml), the standing robot's cameras, and a run of
// the detector on a rendered 640x480 image without a field boundary.
#pragma once

#include <cstdint>
#include <vector>

#include "services/common/color/green_classifier.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/runtime/params.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles::test {

inline const runtime::Params& yaml()
{
  static const runtime::Params p = runtime::Params::load(runtime::config_dir() / "visual_obstacles.yaml");
  return p;
}

// The detector's parameters from config/visual_obstacles.yaml. A test that needs another value
// sets that member on its copy and says why.
inline Params params()
{
  static const Params p = params_table().read(yaml());
  return p;
}

// The YAML's green box (the scene's colours are chosen against it, scene.hpp).
inline const color::GreenClassifier& green()
{
  static const color::GreenClassifier g(color::read_green_box(yaml(), "green"));
  return g;
}

inline Detector detector(const Params& p = params())
{
  return Detector(p, green());
}

inline geometry::CameraMatrix upper()
{
  return geometry::standing_camera_matrix(geometry::CameraId::Upper);
}
inline geometry::CameraMatrix lower()
{
  return geometry::standing_camera_matrix(geometry::CameraId::Lower);
}

inline color::YuyvView view(const std::vector<uint8_t>& img)
{
  return color::YuyvView(img.data(), 640, 480);
}

inline const Result& run(Detector& d, const geometry::CameraMatrix& cm, int camera, const std::vector<uint8_t>& img,
                         geometry::Pose2 odo = {}, uint64_t stamp = 1'000'000'000)
{
  return d.process(view(img), cm, camera, {}, odo, stamp);
}

// Where the detector reports an obstacle whose feet's front (the near outline on the ground) is at
// `front`, robot-relative: clustering.foot_depth_offset_m further along the ground ray from the
// camera (the YAML's 0.08 m: toes -> obstacle centre).
inline Eigen::Vector2d reported_foot(const geometry::CameraMatrix& cm, const Eigen::Vector2d& front)
{
  const Eigen::Vector2d camera(cm.position().x(), cm.position().y());
  return front + (front - camera).normalized() * params().foot_depth_offset_m;
}

inline int count_state(const Result& r, Spot::State s)
{
  int n = 0;
  for (const auto& sp : r.spots) n += sp.state == s;
  return n;
}

}  // namespace naostack::visual_obstacles::test
