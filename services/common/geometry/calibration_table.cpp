#include "services/common/geometry/calibration_table.hpp"

#include <cstdio>

namespace naostack::geometry {

namespace {
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
}

const runtime::ParamTable<ExtrinsicCalibration>& calibration_table()
{
  const runtime::Limits cam = runtime::in(-kMaxCameraCorrectionDeg, kMaxCameraCorrectionDeg);
  const runtime::Limits body = runtime::in(-kMaxBodyCorrectionDeg, kMaxBodyCorrectionDeg);
  static const auto camera =
      runtime::ParamTable<CameraCorrection>()
          .number("roll_deg", &CameraCorrection::roll_rad, cam, "deg",
                  "rotation about the optical axis after the nominal mounting (naostack-calibrate fits it)", kRadPerDeg)
          .number("pitch_deg", &CameraCorrection::pitch_rad, cam, "deg",
                  "pitch after the nominal mounting, positive looks further down", kRadPerDeg)
          .number("yaw_deg", &CameraCorrection::yaw_rad, cam, "deg",
                  "yaw after the nominal mounting, positive turns left", kRadPerDeg);
  static const auto t = runtime::ParamTable<ExtrinsicCalibration>()
                            .nested("upper.", &ExtrinsicCalibration::upper, camera)
                            .nested("lower.", &ExtrinsicCalibration::lower, camera)
                            .number("body_roll_deg", &ExtrinsicCalibration::body_roll_rad, body, "deg",
                                    "added to the IMU's torso angle X (roll) for both cameras", kRadPerDeg)
                            .number("body_pitch_deg", &ExtrinsicCalibration::body_pitch_rad, body, "deg",
                                    "added to the IMU's torso angle Y (pitch) for both cameras", kRadPerDeg);
  return t;
}

ExtrinsicCalibration read_calibration(const std::filesystem::path& config_dir, const std::filesystem::path& overlay_dir)
{
  std::vector<std::filesystem::path> overlays;
  if (!overlay_dir.empty() && std::filesystem::exists(overlay_dir / "camera.yaml"))
    overlays.push_back(overlay_dir / "camera.yaml");
  return calibration_table().read(runtime::Params::load(config_dir / "camera.yaml", overlays), "calibration.");
}

std::string calibration_yaml(const ExtrinsicCalibration& c)
{
  auto deg = [](double rad) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", rad / kRadPerDeg);
    std::string s = b;
    return s == "-0.000" ? std::string("0.000") : s;
  };
  auto cam = [&](const char* name, const CameraCorrection& k) {
    return std::string("  ") + name + ":\n    roll_deg: " + deg(k.roll_rad) + "\n    pitch_deg: " + deg(k.pitch_rad) +
           "\n    yaw_deg: " + deg(k.yaw_rad) + "\n";
  };
  return "calibration:\n" + cam("upper", c.upper) + cam("lower", c.lower) + "  body_roll_deg: " + deg(c.body_roll_rad) +
         "\n  body_pitch_deg: " + deg(c.body_pitch_rad) + "\n";
}

}  // namespace naostack::geometry
