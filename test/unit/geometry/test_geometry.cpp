// Kinematics and projection of naostack_geometry.
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "services/common/geometry/geometry.hpp"

using namespace naostack::geometry;

namespace {
constexpr double kPi = 3.14159265358979323846;

// A camera at height h, pitched down by pitch (positive down), no roll/yaw, at the origin.
CameraMatrix level_camera(double h, double pitch)
{
  CameraMatrix cm;
  cm.camera_to_ground = Eigen::Isometry3d::Identity();
  cm.camera_to_ground.linear() = rot_y(pitch);
  cm.camera_to_ground.translation() = Eigen::Vector3d(0, 0, h);
  return cm;
}
}  // namespace

TEST(Geometry, IntrinsicsFollowOpeningAngles)
{
  const Intrinsics i = Intrinsics::nao_v6(640, 480);
  EXPECT_NEAR(std::atan(320.0 / i.focal_px_x) * 2 * 180 / kPi, 56.3, 1e-9);
  EXPECT_NEAR(std::atan(240.0 / i.focal_px_y) * 2 * 180 / kPi, 43.7, 1e-9);
  EXPECT_DOUBLE_EQ(i.center_px_x, 320);
  const Intrinsics hi = Intrinsics::nao_v6(1280, 960);
  EXPECT_NEAR(hi.focal_px_x, 2 * i.focal_px_x, 1e-9);
}

TEST(Geometry, StraightLegsGiveTorsoHeightFromLinkLengths)
{
  JointAngles j{};
  const auto& d = nao_v6();
  EXPECT_NEAR(torso_height_m(j, 0, 0), d.hip_offset_z + d.thigh_length + d.tibia_length + d.foot_height, 1e-12);
  // Bent knees (hip -a, knee 2a, ankle -a) shorten the leg by cos(a).
  j[LHipPitch] = j[RHipPitch] = -0.4f;
  j[LKneePitch] = j[RKneePitch] = 0.8f;
  j[LAnklePitch] = j[RAnklePitch] = -0.4f;
  EXPECT_NEAR(torso_height_m(j, 0, 0),
              d.hip_offset_z + (d.thigh_length + d.tibia_length) * std::cos(0.4f) + d.foot_height, 1e-6);
  // The sole stays flat: its rotation is the identity.
  EXPECT_TRUE(sole_to_torso(j, true).linear().isApprox(Eigen::Matrix3d::Identity(), 1e-6));
}

TEST(Geometry, StandingCamerasHaveNaoHeights)
{
  const CameraMatrix up = standing_camera_matrix(CameraId::Upper);
  const CameraMatrix lo = standing_camera_matrix(CameraId::Lower);
  // Torso 0.317 m + neck 0.1265 + camera z offsets.
  EXPECT_NEAR(up.height_m(), torso_height_m(standing_joint_angles(), 0, 0) + 0.1265 + 0.06364, 1e-9);
  EXPECT_NEAR(lo.height_m(), torso_height_m(standing_joint_angles(), 0, 0) + 0.1265 + 0.01774, 1e-9);
  EXPECT_GT(up.height_m(), 0.45);
  EXPECT_LT(up.height_m(), 0.55);
  EXPECT_NEAR(up.position().x(), 0.05871, 1e-9);
  // Head straight: the upper camera's horizon is 1.2 deg above the centre row.
  EXPECT_NEAR(*horizon_row(up), 240 - up.intrinsics.focal_px_y * std::tan(1.2 * kPi / 180), 1e-6);
  // The lower camera looks 39.7 deg down: its horizon is far above the image.
  EXPECT_LT(*horizon_row(lo), -200);
}

TEST(Geometry, KnownPitchGivesKnownHorizonRow)
{
  for (double pitch : {-0.3, 0.0, 0.1, 0.5}) {
    const CameraMatrix cm = level_camera(0.5, pitch);
    const double expected = 240 - cm.intrinsics.focal_px_y * std::tan(pitch);
    EXPECT_NEAR(*horizon_row(cm), expected, 1e-9) << pitch;
    EXPECT_NEAR(*horizon_row(cm, 0.0), expected, 1e-9);  // no roll: flat horizon
  }
  // Head pitch compensating the camera's own pitch: horizon exactly at the centre row.
  const CameraMatrix up = standing_camera_matrix(CameraId::Upper, 0.0, -nao_v6().upper_camera_pitch_rad);
  EXPECT_NEAR(*horizon_row(up), 240.0, 1e-4);  // head pitch is a float
  // A rolled camera tilts the horizon: the two image sides differ.
  CameraMatrix rolled = level_camera(0.5, 0.0);
  rolled.camera_to_ground.linear() = rot_x(0.1);
  EXPECT_NEAR(*horizon_row(rolled, 0) - *horizon_row(rolled, 640),
              2 * 320 * std::tan(0.1) * rolled.intrinsics.focal_px_y / rolled.intrinsics.focal_px_x, 1e-6);
}

TEST(Geometry, PixelAboveHorizonDoesNotHitGround)
{
  const CameraMatrix cm = level_camera(0.5, 0.2);
  const double h = *horizon_row(cm);
  EXPECT_FALSE(image_to_field(cm, {320, h - 1}).has_value());
  EXPECT_TRUE(image_to_field(cm, {320, h + 1}).has_value());
  // Behind the camera never projects into the image.
  EXPECT_FALSE(field_to_image(cm, Eigen::Vector2d(-1.0, 0.0)).has_value());
}

TEST(Geometry, CentrePixelHitsGroundAtPitchDistance)
{
  const CameraMatrix cm = level_camera(0.5, kPi / 4);
  const auto p = image_to_field(cm, {320, 240});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 0.5, 1e-9);
  EXPECT_NEAR(p->y(), 0.0, 1e-9);
  // Left of the image centre is left (+y) on the field.
  EXPECT_GT(image_to_field(cm, {100, 240})->y(), 0.0);
}

TEST(Geometry, PixelFieldPixelRoundTrips)
{
  for (CameraId cam : {CameraId::Upper, CameraId::Lower}) {
    for (double yaw : {-0.8, 0.0, 0.5}) {
      for (double pitch : {-0.2, 0.0, 0.3}) {
        for (double tilt : {-0.05, 0.0, 0.08}) {
          JointAngles j = standing_joint_angles();
          j[HeadYaw] = static_cast<float>(yaw);
          j[HeadPitch] = static_cast<float>(pitch);
          const CameraMatrix cm = camera_matrix(cam, j, tilt, -tilt / 2);
          int tested = 0;
          for (double v = 0.5; v < 480; v += 37) {
            for (double u = 0.5; u < 640; u += 53) {
              const auto f = image_to_field(cm, {u, v});
              if (!f) continue;
              const auto back = field_to_image(cm, *f);
              ASSERT_TRUE(back);
              EXPECT_NEAR(back->x(), u, 1e-6);
              EXPECT_NEAR(back->y(), v, 1e-6);
              ++tested;
            }
          }
          EXPECT_GT(tested, 10);
        }
      }
    }
  }
  // Field -> pixel -> field, also on a raised plane (obstacle tops).
  const CameraMatrix cm = standing_camera_matrix(CameraId::Upper, 0.3, 0.2);
  for (double x : {0.5, 1.0, 2.5, 4.0}) {
    for (double y : {-1.0, 0.0, 0.7}) {
      const auto px = field_to_image(cm, Eigen::Vector3d(x, y, 0.2));
      ASSERT_TRUE(px);
      const auto f = image_to_field(cm, *px, 0.2);
      ASSERT_TRUE(f);
      EXPECT_NEAR(f->x(), x, 1e-9);
      EXPECT_NEAR(f->y(), y, 1e-9);
    }
  }
}

TEST(Geometry, LineWidthShrinksWithDistanceAndMatchesDepth)
{
  const CameraMatrix cm = level_camera(0.5, 0.4);
  const double h = *horizon_row(cm);
  EXPECT_EQ(line_width_px(cm, h - 5), 0.0);
  double prev = 0;
  for (double v = h + 10; v < 480; v += 40) {
    const double w = line_width_px(cm, v);
    EXPECT_GT(w, prev);
    prev = w;
    // At the centre column a ground step along the row is depth / f per pixel.
    const auto p = image_to_field(cm, {320, v});
    const Eigen::Vector3d c = cm.camera_to_ground.inverse() * Eigen::Vector3d(p->x(), p->y(), 0);
    EXPECT_NEAR(w, cm.intrinsics.focal_px_x * 0.05 / c.x(), 1e-3 * w);
  }
}

TEST(Geometry, UprightHeightIsImageDistanceOfFootAndTop)
{
  const CameraMatrix cm = level_camera(0.5, 0.0);
  // Camera level: an upright 0.5 m at 2 m spans from the centre row down to f * 0.5 / 2.
  EXPECT_NEAR(upright_height_px(cm, {2.0, 0.0}, 0.5), cm.intrinsics.focal_px_y * 0.25, 1e-9);
}

TEST(Geometry, PoseTransformsInvert)
{
  const Pose2 p{1.0, -2.0, 0.7};
  const Eigen::Vector2d f(3.0, 1.5);
  const Eigen::Vector2d r = p.to_robot(f);
  EXPECT_TRUE(p.to_field(r).isApprox(f, 1e-12));
  const Pose2 id = p * p.inverse();
  EXPECT_NEAR(id.x, 0, 1e-12);
  EXPECT_NEAR(id.y, 0, 1e-12);
  EXPECT_NEAR(id.theta, 0, 1e-12);
  // Heading pi/2: a point 1 m ahead is +1 in field y.
  const Pose2 q{0, 0, kPi / 2};
  EXPECT_NEAR(q.to_field({1, 0}).y(), 1.0, 1e-12);
  EXPECT_NEAR(normalize_angle(2.5 * kPi), 0.5 * kPi, 1e-9);
  EXPECT_NEAR(normalize_angle(-0.5 - 4 * kPi), -0.5, 1e-9);
}

namespace {
// Shape of the generated nao::CameraMatrix accessors.
struct FakeMsg {
  std::array<float, 9> r{};
  std::array<float, 3> t{};
  float fx = 0, fy = 0, cx = 0, cy = 0;
  bool v = false;
  std::array<float, 9>& rotation() { return r; }
  const std::array<float, 9>& rotation() const { return r; }
  std::array<float, 3>& translation_m() { return t; }
  const std::array<float, 3>& translation_m() const { return t; }
  void focal_px_x(float x) { fx = x; }
  float focal_px_x() const { return fx; }
  void focal_px_y(float x) { fy = x; }
  float focal_px_y() const { return fy; }
  void center_px_x(float x) { cx = x; }
  float center_px_x() const { return cx; }
  void center_px_y(float x) { cy = x; }
  float center_px_y() const { return cy; }
  void valid(bool x) { v = x; }
  bool valid() const { return v; }
};
}  // namespace

TEST(Geometry, MessageConversionRoundTrips)
{
  const CameraMatrix cm = standing_camera_matrix(CameraId::Lower, 0.4, 0.1);
  FakeMsg m;
  to_msg(cm, m);
  EXPECT_TRUE(m.v);
  const CameraMatrix back = from_msg(m);
  EXPECT_TRUE(back.camera_to_ground.matrix().isApprox(cm.camera_to_ground.matrix(), 1e-6));
  EXPECT_NEAR(back.intrinsics.focal_px_x, cm.intrinsics.focal_px_x, 1e-3);
  EXPECT_EQ(back.intrinsics.width, 640);
}

TEST(Geometry, ExtrinsicCalibrationRotatesTheCameraAfterItsMountingAndTiltsTheBody)
{
  JointAngles j = standing_joint_angles();
  j[HeadYaw] = 0.4f;
  j[HeadPitch] = 0.2f;
  const double ax = 0.03, ay = -0.02;
  const Intrinsics in = Intrinsics::nao_v6();
  // Zero corrections: the nominal camera matrix, exactly.
  for (const CameraId cam : {CameraId::Upper, CameraId::Lower}) {
    EXPECT_TRUE(camera_matrix(cam, j, ax, ay, ExtrinsicCalibration{}, in)
                    .camera_to_ground.isApprox(camera_matrix(cam, j, ax, ay, in).camera_to_ground, 1e-12));
  }
  // A camera's correction is a rotation in the camera frame: same position, the optical axis
  // turned by the pitch correction (positive: further down), the other camera untouched.
  ExtrinsicCalibration c;
  c.upper.pitch_rad = 2.0 * kPi / 180;
  const CameraMatrix nominal = camera_matrix(CameraId::Upper, j, ax, ay, in);
  const CameraMatrix corrected = camera_matrix(CameraId::Upper, j, ax, ay, c, in);
  EXPECT_TRUE(corrected.position().isApprox(nominal.position(), 1e-12));
  const Eigen::Vector3d axis_n = nominal.camera_to_ground.linear().col(0);
  const Eigen::Vector3d axis_c = corrected.camera_to_ground.linear().col(0);
  EXPECT_NEAR(std::acos(axis_n.dot(axis_c)), c.upper.pitch_rad, 1e-9);
  EXPECT_LT(axis_c.z(), axis_n.z());  // looks further down
  EXPECT_TRUE(camera_matrix(CameraId::Lower, j, ax, ay, c, in)
                  .camera_to_ground.isApprox(camera_matrix(CameraId::Lower, j, ax, ay, in).camera_to_ground, 1e-12));
  // Roll turns about the optical axis: the axis stays, the horizon tilts.
  ExtrinsicCalibration r;
  r.upper.roll_rad = 1.0 * kPi / 180;
  const CameraMatrix rolled = camera_matrix(CameraId::Upper, j, ax, ay, r, in);
  EXPECT_TRUE(rolled.camera_to_ground.linear().col(0).isApprox(axis_n, 1e-12));
  // The body correction is the IMU's angles corrected: the same as other torso angles.
  ExtrinsicCalibration b;
  b.body_roll_rad = 0.01;
  b.body_pitch_rad = -0.015;
  for (const CameraId cam : {CameraId::Upper, CameraId::Lower}) {
    EXPECT_TRUE(
        camera_matrix(cam, j, ax, ay, b, in)
            .camera_to_ground.isApprox(camera_matrix(cam, j, ax + 0.01, ay - 0.015, in).camera_to_ground, 1e-12));
  }
}
