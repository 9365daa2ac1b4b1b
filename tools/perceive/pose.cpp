#include "tools/perceive/pose.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace naostack::perceive {

namespace geo = naostack::geometry;

const char* to_string(PoseSource s)
{
  switch (s) {
    case PoseSource::File:
      return "file";
    case PoseSource::Options:
      return "options";
    case PoseSource::Fallback:
      return "fallback";
  }
  return "?";
}

CameraPose read_pose_file(const std::filesystem::path& path)
{
  const std::string name = path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(name);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(name + ": cannot open pose file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ": not a YAML/JSON pose file: " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(name + ": a pose file is a map of head_yaw, head_pitch, ...");
  static const std::set<std::string> known{"head_yaw", "head_pitch", "torso_angle_x", "torso_angle_y",
                                           "x",        "y",          "heading"};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) throw std::runtime_error(name + ": unknown key '" + key + "'");
  }
  auto number = [&](const char* key, bool required) -> std::optional<double> {
    const YAML::Node v = root[key];
    if (!v) {
      if (required) throw std::runtime_error(name + ": missing key '" + std::string(key) + "'");
      return std::nullopt;
    }
    double d = 0;
    try {
      d = v.as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name + ": '" + std::string(key) + "' is not a number");
    }
    if (!std::isfinite(d)) throw std::runtime_error(name + ": '" + std::string(key) + "' is not finite");
    return d;
  };
  CameraPose p;
  p.head_yaw_rad = *number("head_yaw", true);
  p.head_pitch_rad = *number("head_pitch", true);
  p.torso_angle_x_rad = *number("torso_angle_x", true);
  p.torso_angle_y_rad = *number("torso_angle_y", true);
  const auto x = number("x", false), y = number("y", false), h = number("heading", false);
  if (x || y || h) {
    if (!x || !y || !h) throw std::runtime_error(name + ": the field place needs all of x, y and heading");
    p.field_place = geo::Pose2{*x, *y, *h};
  }
  return p;
}

geo::CameraMatrix camera_matrix(const CameraPose& pose, geo::CameraId cam, int width, int height)
{
  return camera_matrix(pose, cam, width, height, geo::ExtrinsicCalibration{});
}

geo::CameraMatrix camera_matrix(const CameraPose& pose, geo::CameraId cam, int width, int height,
                                const geo::ExtrinsicCalibration& calibration)
{
  auto joints = geo::standing_joint_angles();
  joints[geo::HeadYaw] = static_cast<float>(pose.head_yaw_rad);
  joints[geo::HeadPitch] = static_cast<float>(pose.head_pitch_rad);
  return geo::camera_matrix(cam, joints, pose.torso_angle_x_rad, pose.torso_angle_y_rad, calibration,
                            geo::Intrinsics::nao_v6(width, height));
}

CameraPose fallback_pose(geo::CameraId cam, int width, int height)
{
  // Horizon above the image in every column (both corners suffice: without roll it is level).
  auto clear = [&](const CameraPose& p) {
    const auto cm = camera_matrix(p, cam, width, height);
    for (const double u : {0.0, static_cast<double>(width)}) {
      const auto h = geo::horizon_row(cm, u);
      if (h && *h > -kFallbackHorizonMarginPx) return false;
    }
    return true;
  };
  // The horizon rises monotonically with the head pitch: bisect up to the NAO's head pitch
  // limit (0.5149 rad) to 1e-5 rad (well under a pixel).
  CameraPose p;
  double lo = 0, hi = 0.5149;
  p.head_pitch_rad = hi;
  if (!clear(p))
    throw std::runtime_error("no head pitch puts the horizon above a " + std::to_string(width) + "x" +
                             std::to_string(height) + " image");
  p.head_pitch_rad = lo;
  if (clear(p)) return p;
  while (hi - lo > 1e-5) {
    p.head_pitch_rad = (lo + hi) / 2;
    (clear(p) ? hi : lo) = p.head_pitch_rad;
  }
  p.head_pitch_rad = hi;
  return p;
}

std::string pose_json(const CameraPose& pose, PoseSource source)
{
  std::ostringstream s;
  s.precision(6);
  s << "{\"source\":\"" << to_string(source) << "\",\"head_yaw\":" << pose.head_yaw_rad
    << ",\"head_pitch\":" << pose.head_pitch_rad << ",\"torso_angle_x\":" << pose.torso_angle_x_rad
    << ",\"torso_angle_y\":" << pose.torso_angle_y_rad;
  if (pose.field_place)
    s << ",\"x\":" << pose.field_place->x << ",\"y\":" << pose.field_place->y
      << ",\"heading\":" << pose.field_place->theta;
  s << "}";
  return s.str();
}

}  // namespace naostack::perceive
