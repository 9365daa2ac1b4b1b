// The extrinsic calibration fit (tools/calibrate) on rendered images: the simulator renders the
// field through a camera whose mounting is off by a known offset, the fit starts from the nominal
// model and must find the offset again, and the residual must fall.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "services/common/geometry/calibration_table.hpp"
#include "sim/render/render.hpp"
#include "test/support/process.hpp"
#include "tools/calibrate/calibration.hpp"

using namespace naostack;
using geometry::CameraId;

namespace {
constexpr double kDeg = M_PI / 180.0;
// Stated tolerance of the fit on rendered images, per correction.
constexpr double kToleranceDeg = 0.2;

std::filesystem::path config_dir()
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  return c ? c : "config";
}

struct Rendered {
  std::vector<uint8_t> yuyv;
  calibrate::Shot shot;
};

// Our robot standing at `place` with the head at (yaw, pitch), rendered by a camera whose
// mounting is `truth`; the shot carries what the robot knows: joints, torso angles, place.
Rendered render(const sim::World& w, sim::Renderer& r, CameraId cam, const geometry::ExtrinsicCalibration& truth,
                uint64_t index)
{
  Rendered out;
  sim::WorldState st;
  w.at(0.0, st);
  const geometry::CameraMatrix cm = geometry::camera_matrix(cam, st.joints, st.torso_angle_x, st.torso_angle_y, truth,
                                                            geometry::Intrinsics::nao_v6());
  out.yuyv.resize(r.frame_bytes());
  r.render(st, cm, index, out.yuyv.data());
  out.shot.name = std::string("rendered ") + (cam == CameraId::Upper ? "upper" : "lower");
  out.shot.camera = cam;
  out.shot.joints = st.joints;
  out.shot.torso_angle_x_rad = st.torso_angle_x;
  out.shot.torso_angle_y_rad = st.torso_angle_y;
  out.shot.place = st.robot;
  return out;
}

sim::Scenario scenario(double x, double y, double theta, double head_yaw, double head_pitch)
{
  sim::Scenario s = sim::load_scenario(config_dir() / "scenarios" / "empty_field.yaml");
  s.robot_path.keys = {{0.0, {x, y, theta}}};
  s.head = {};
  s.head.yaw_offset_rad = head_yaw;
  s.head.pitch_rad = head_pitch;
  s.lighting.variation = 0;
  return s;
}

void expect_recovered(const geometry::CameraCorrection& got, const geometry::CameraCorrection& want, const char* cam)
{
  EXPECT_NEAR(got.roll_rad / kDeg, want.roll_rad / kDeg, kToleranceDeg) << cam << " roll";
  EXPECT_NEAR(got.pitch_rad / kDeg, want.pitch_rad / kDeg, kToleranceDeg) << cam << " pitch";
  EXPECT_NEAR(got.yaw_rad / kDeg, want.yaw_rad / kDeg, kToleranceDeg) << cam << " yaw";
}

void print(const char* what, const calibrate::Result& r)
{
  std::printf("%s: residual %.2f -> %.2f px, matched %d, median %.2f px, %d iterations\n", what, r.residual_before_px,
              r.residual_after_px, r.matched, r.median_after_px, r.iterations);
  for (const auto& s : r.shots)
    std::printf("  %s: %d line points, %d border points, %d samples, %d matched, %.2f -> %.2f px\n", s.name.c_str(),
                s.line_points, s.border_points, s.samples, s.matched, s.residual_before_px, s.residual_after_px);
  for (size_t k = 0; k < r.fitted.size(); ++k)
    std::printf("  sigma %s %.3f deg\n", r.fitted[k].c_str(), r.sigma_deg[k]);
  std::printf("  upper roll %.3f pitch %.3f yaw %.3f, lower roll %.3f pitch %.3f yaw %.3f, body %.3f %.3f deg\n",
              r.calibration.upper.roll_rad / kDeg, r.calibration.upper.pitch_rad / kDeg,
              r.calibration.upper.yaw_rad / kDeg, r.calibration.lower.roll_rad / kDeg,
              r.calibration.lower.pitch_rad / kDeg, r.calibration.lower.yaw_rad / kDeg,
              r.calibration.body_roll_rad / kDeg, r.calibration.body_pitch_rad / kDeg);
}
}  // namespace

TEST(Calibration, RecoversAKnownUpperCameraOffsetFromARenderedImage)
{
  geometry::ExtrinsicCalibration truth;
  truth.upper = {-1.0 * kDeg, 2.0 * kDeg, 0.5 * kDeg};  // roll -1, pitch +2, yaw +0.5 deg
  const sim::World w(scenario(-2.0, 0.8, 0.2, 0.0, 0.25));
  sim::Renderer r(w);
  Rendered a = render(w, r, CameraId::Upper, truth, 1);
  a.shot.image = color::YuyvView(a.yuyv.data(), 640, 480);

  const auto d = calibrate::Detectors::load(config_dir());
  const calibrate::Options o;
  const auto res = calibrate::fit({a.shot}, eval_real::FieldModel::spl(), d, o);
  print("upper", res);
  expect_recovered(res.calibration.upper, truth.upper, "upper");
  EXPECT_LT(res.residual_after_px, res.residual_before_px / 2);
  EXPECT_LT(res.residual_after_px, 1.5);
  EXPECT_GT(res.matched, 200);
  // Only the upper camera was seen: the lower one's corrections are not touched.
  EXPECT_EQ(res.calibration.lower.pitch_rad, 0.0);
  EXPECT_EQ(res.fitted.size(), 3u);
}

TEST(Calibration, RecoversAKnownLowerCameraOffsetFromARenderedImage)
{
  // Lines 1 m and more away: the renderer's 1 cm label map moves a line's edge by up to 5 mm,
  // which is several pixels at the lower camera's nearest lines.
  geometry::ExtrinsicCalibration truth;
  truth.lower = {1.0 * kDeg, -1.5 * kDeg, -0.8 * kDeg};
  const sim::World w(scenario(-1.5, 0.6, -0.2, 0.0, -0.25));
  sim::Renderer r(w);
  Rendered a = render(w, r, CameraId::Lower, truth, 2);
  a.shot.image = color::YuyvView(a.yuyv.data(), 640, 480);
  const auto res = calibrate::fit({a.shot}, eval_real::FieldModel::spl(), calibrate::Detectors::load(config_dir()), {});
  print("lower", res);
  expect_recovered(res.calibration.lower, truth.lower, "lower");
  EXPECT_LT(res.residual_after_px, res.residual_before_px / 2);
  EXPECT_LT(res.residual_after_px, 1.5);
  EXPECT_EQ(res.calibration.upper.pitch_rad, 0.0);
}

TEST(Calibration, RecoversBodyAndCameraOffsetsFromSeveralHeadYaws)
{
  // The body's tilt moves both cameras alike and turns with the torso, not with the head: images
  // at three head yaws with both cameras tell it apart from the cameras' own corrections.
  geometry::ExtrinsicCalibration truth;
  truth.upper = {0.5 * kDeg, 1.0 * kDeg, -0.5 * kDeg};
  truth.lower = {-0.5 * kDeg, 0.8 * kDeg, 0.3 * kDeg};
  truth.body_roll_rad = -0.8 * kDeg;
  truth.body_pitch_rad = 1.2 * kDeg;
  std::vector<Rendered> shots;
  uint64_t index = 10;
  for (const double yaw : {-0.7, 0.0, 0.7}) {
    const sim::World wu(scenario(-2.0, 0.4, 0.1, yaw, 0.25));
    sim::Renderer ru(wu);
    shots.push_back(render(wu, ru, CameraId::Upper, truth, index++));
    const sim::World wl(scenario(-1.5, 0.6, -0.2, yaw, -0.25));
    sim::Renderer rl(wl);
    shots.push_back(render(wl, rl, CameraId::Lower, truth, index++));
  }
  std::vector<calibrate::Shot> in;
  for (auto& s : shots) {
    s.shot.image = color::YuyvView(s.yuyv.data(), 640, 480);
    in.push_back(s.shot);
  }
  calibrate::Options o;
  o.fit_body = true;
  const auto res = calibrate::fit(in, eval_real::FieldModel::spl(), calibrate::Detectors::load(config_dir()), o);
  print("body", res);
  EXPECT_EQ(res.fitted.size(), 8u);
  EXPECT_NEAR(res.calibration.body_roll_rad / kDeg, truth.body_roll_rad / kDeg, kToleranceDeg);
  EXPECT_NEAR(res.calibration.body_pitch_rad / kDeg, truth.body_pitch_rad / kDeg, kToleranceDeg);
  expect_recovered(res.calibration.upper, truth.upper, "upper");
  expect_recovered(res.calibration.lower, truth.lower, "lower");
  EXPECT_LT(res.residual_after_px, res.residual_before_px / 2);
}

TEST(Calibration, BadInputIsNamed)
{
  const auto d = calibrate::Detectors::load(config_dir());
  const auto field = eval_real::FieldModel::spl();
  auto message = [&](const std::vector<calibrate::Shot>& shots) {
    try {
      calibrate::fit(shots, field, d, {});
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({}).find("no images given"), std::string::npos);

  const sim::World w(scenario(-2.0, 0.8, 0.2, 0.0, 0.25));
  sim::Renderer r(w);
  Rendered a = render(w, r, CameraId::Upper, {}, 1);
  // Wrong size: the same bytes as a 320x960 image.
  calibrate::Shot wrong = a.shot;
  wrong.name = "small.png";
  wrong.image = color::YuyvView(a.yuyv.data(), 320, 960);
  const std::string size_msg = message({wrong});
  EXPECT_NE(size_msg.find("small.png: image is 320x960"), std::string::npos) << size_msg;

  // Plain carpet without a line: field colour, but no lines.
  std::vector<uint8_t> green(640 * 480 * 2);
  for (size_t i = 0; i < green.size(); i += 4) {
    green[i] = green[i + 2] = static_cast<uint8_t>(90 + (i / 4 * 7919) % 9);
    green[i + 1] = 90;
    green[i + 3] = 80;
  }
  calibrate::Shot carpet = a.shot;
  carpet.name = "carpet.png";
  carpet.image = color::YuyvView(green.data(), 640, 480);
  const std::string lines_msg = message({carpet});
  EXPECT_NE(lines_msg.find("carpet.png: no field lines found"), std::string::npos) << lines_msg;

  // A grey wall: no field colour at all.
  std::vector<uint8_t> grey(640 * 480 * 2, 128);
  calibrate::Shot wall = a.shot;
  wall.name = "wall.png";
  wall.image = color::YuyvView(grey.data(), 640, 480);
  const std::string wall_msg = message({wall});
  EXPECT_NE(wall_msg.find("wall.png: no field colour found"), std::string::npos) << wall_msg;

  // The right image at a wrong place (4 m off): nothing matches.
  calibrate::Shot lost = a.shot;
  lost.image = color::YuyvView(a.yuyv.data(), 640, 480);
  lost.place = {2.5, -2.5, 2.5};
  const std::string place_msg = message({lost});
  EXPECT_NE(place_msg.find("is the robot's place on the field right"), std::string::npos) << place_msg;
}

TEST(CalibrationTable, OverlayFileSetsTheCorrectionsAndNoFileGivesZeros)
{
  // config/camera.yaml holds zeros; a robot's overlay as naostack-calibrate writes it changes them.
  const auto none = geometry::read_calibration(config_dir());
  EXPECT_EQ(none.upper.pitch_rad, 0.0);
  EXPECT_EQ(none.body_roll_rad, 0.0);
  test::TempDir dir("naostack-calibtable");
  geometry::ExtrinsicCalibration c;
  c.upper = {0.25 * kDeg, -1.5 * kDeg, 2.0 * kDeg};
  c.lower.pitch_rad = 0.75 * kDeg;
  c.body_pitch_rad = -0.5 * kDeg;
  dir.write("camera.yaml", geometry::calibration_yaml(c));
  const auto got = geometry::read_calibration(config_dir(), dir.path());
  EXPECT_NEAR(got.upper.roll_rad, c.upper.roll_rad, 1e-9);
  EXPECT_NEAR(got.upper.pitch_rad, c.upper.pitch_rad, 1e-9);
  EXPECT_NEAR(got.upper.yaw_rad, c.upper.yaw_rad, 1e-9);
  EXPECT_NEAR(got.lower.pitch_rad, c.lower.pitch_rad, 1e-9);
  EXPECT_NEAR(got.body_pitch_rad, c.body_pitch_rad, 1e-9);
  // Out of the limits: the error names the file and the key.
  dir.write("camera.yaml", "calibration:\n  upper:\n    pitch_deg: 12.0\n");
  try {
    geometry::read_calibration(config_dir(), dir.path());
    ADD_FAILURE() << "no error for 12 deg";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("calibration.upper.pitch_deg"), std::string::npos) << m;
    EXPECT_NE(m.find("-10..10"), std::string::npos) << m;
  }
}
