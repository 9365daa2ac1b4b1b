#include "services/common/geometry/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace naostack::geometry {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double deg(double d)
{
  return d * kPi / 180.0;
}

Eigen::Isometry3d translate(double x, double y, double z)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}
Eigen::Isometry3d rotate(const Eigen::Matrix3d& r)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  return t;
}
}  // namespace

const RobotDimensions& nao_v6()
{
  static const RobotDimensions d;
  return d;
}

Intrinsics Intrinsics::nao_v6(int width, int height)
{
  // Opening angles 56.3 x 43.7 deg (DESIGN.md §6): f = (size/2) / tan(angle/2).
  Intrinsics i;
  i.width = width;
  i.height = height;
  i.focal_px_x = (width / 2.0) / std::tan(deg(56.3) / 2.0);
  i.focal_px_y = (height / 2.0) / std::tan(deg(43.7) / 2.0);
  i.center_px_x = width / 2.0;
  i.center_px_y = height / 2.0;
  return i;
}

Eigen::Matrix3d rot_x(double a)
{
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double a)
{
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a)
{
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Isometry3d head_to_torso(double head_yaw_rad, double head_pitch_rad, const RobotDimensions& d)
{
  return translate(0, 0, d.neck_offset_z) * rotate(rot_z(head_yaw_rad)) * rotate(rot_y(head_pitch_rad));
}

Eigen::Isometry3d camera_to_head(CameraId cam, const RobotDimensions& d)
{
  if (cam == CameraId::Upper)
    return translate(d.upper_camera_x, 0, d.upper_camera_z) * rotate(rot_y(d.upper_camera_pitch_rad));
  return translate(d.lower_camera_x, 0, d.lower_camera_z) * rotate(rot_y(d.lower_camera_pitch_rad));
}

Eigen::Isometry3d sole_to_torso(const JointAngles& j, bool left, const RobotDimensions& d)
{
  // NAO leg chain: hip offset, HipYawPitch about an axis 45 deg between y and z (shared by both
  // legs, mirrored), HipRoll (x), HipPitch (y), thigh, KneePitch, tibia, AnklePitch, AnkleRoll, foot.
  const double side = left ? 1.0 : -1.0;
  const Eigen::Vector3d yaw_pitch_axis = Eigen::Vector3d(0, 1, -side).normalized();
  const double hip_roll = left ? j[LHipRoll] : j[RHipRoll];
  const double hip_pitch = left ? j[LHipPitch] : j[RHipPitch];
  const double knee = left ? j[LKneePitch] : j[RKneePitch];
  const double ankle_pitch = left ? j[LAnklePitch] : j[RAnklePitch];
  const double ankle_roll = left ? j[LAnkleRoll] : j[RAnkleRoll];
  return translate(0, side * d.hip_offset_y, -d.hip_offset_z) *
         rotate(Eigen::AngleAxisd(j[LHipYawPitch], yaw_pitch_axis).toRotationMatrix()) * rotate(rot_x(hip_roll)) *
         rotate(rot_y(hip_pitch)) * translate(0, 0, -d.thigh_length) * rotate(rot_y(knee)) *
         translate(0, 0, -d.tibia_length) * rotate(rot_y(ankle_pitch)) * rotate(rot_x(ankle_roll)) *
         translate(0, 0, -d.foot_height);
}

Eigen::Matrix3d torso_rotation(double angle_x_rad, double angle_y_rad)
{
  return rot_y(angle_y_rad) * rot_x(angle_x_rad);
}

double torso_height_m(const JointAngles& joints, double angle_x_rad, double angle_y_rad, const RobotDimensions& d)
{
  const Eigen::Matrix3d r = torso_rotation(angle_x_rad, angle_y_rad);
  const double zl = (r * sole_to_torso(joints, true, d).translation()).z();
  const double zr = (r * sole_to_torso(joints, false, d).translation()).z();
  return -std::min(zl, zr);  // the lower sole stands on the ground
}

Eigen::Isometry3d camera_to_head(CameraId cam, const CameraCorrection& c, const RobotDimensions& d)
{
  return camera_to_head(cam, d) * rotate(rot_z(c.yaw_rad) * rot_y(c.pitch_rad) * rot_x(c.roll_rad));
}

namespace {
CameraMatrix calibrated_camera_matrix(CameraId cam, double head_yaw_rad, double head_pitch_rad,
                                      double torso_angle_x_rad, double torso_angle_y_rad, double torso_height,
                                      const CameraCorrection& correction, const Intrinsics& intr,
                                      const RobotDimensions& d)
{
  CameraMatrix cm;
  const Eigen::Isometry3d torso_to_ground =
      translate(0, 0, torso_height) * rotate(torso_rotation(torso_angle_x_rad, torso_angle_y_rad));
  cm.camera_to_ground =
      torso_to_ground * head_to_torso(head_yaw_rad, head_pitch_rad, d) * camera_to_head(cam, correction, d);
  cm.intrinsics = intr;
  cm.valid = true;
  return cm;
}
}  // namespace

CameraMatrix camera_matrix(CameraId cam, double head_yaw_rad, double head_pitch_rad, double torso_angle_x_rad,
                           double torso_angle_y_rad, double torso_height, const Intrinsics& intr,
                           const RobotDimensions& d)
{
  return calibrated_camera_matrix(cam, head_yaw_rad, head_pitch_rad, torso_angle_x_rad, torso_angle_y_rad, torso_height,
                                  CameraCorrection{}, intr, d);
}

CameraMatrix camera_matrix(CameraId cam, const JointAngles& joints, double torso_angle_x_rad, double torso_angle_y_rad,
                           const Intrinsics& intr, const RobotDimensions& d)
{
  return camera_matrix(cam, joints, torso_angle_x_rad, torso_angle_y_rad, ExtrinsicCalibration{}, intr, d);
}

CameraMatrix camera_matrix(CameraId cam, const JointAngles& joints, double torso_angle_x_rad, double torso_angle_y_rad,
                           const ExtrinsicCalibration& calibration, const Intrinsics& intr, const RobotDimensions& d)
{
  const double ax = torso_angle_x_rad + calibration.body_roll_rad;
  const double ay = torso_angle_y_rad + calibration.body_pitch_rad;
  return calibrated_camera_matrix(cam, joints[HeadYaw], joints[HeadPitch], ax, ay, torso_height_m(joints, ax, ay, d),
                                  calibration.camera(cam), intr, d);
}

JointAngles standing_joint_angles()
{
  JointAngles j{};
  j[LShoulderPitch] = j[RShoulderPitch] = 1.50f;  // arms hanging
  j[LShoulderRoll] = 0.15f;
  j[RShoulderRoll] = -0.15f;
  j[LElbowYaw] = -1.20f;
  j[RElbowYaw] = 1.20f;
  j[LElbowRoll] = -0.50f;
  j[RElbowRoll] = 0.50f;
  // Walking stand: bent knees, soles flat (hip + knee + ankle pitch = 0).
  j[LHipPitch] = j[RHipPitch] = -0.40f;
  j[LKneePitch] = j[RKneePitch] = 0.80f;
  j[LAnklePitch] = j[RAnklePitch] = -0.40f;
  return j;
}

CameraMatrix standing_camera_matrix(CameraId cam, double head_yaw_rad, double head_pitch_rad, const Intrinsics& intr)
{
  JointAngles j = standing_joint_angles();
  j[HeadYaw] = static_cast<float>(head_yaw_rad);
  j[HeadPitch] = static_cast<float>(head_pitch_rad);
  return camera_matrix(cam, j, 0.0, 0.0, intr);
}

Eigen::Vector3d pixel_ray(const CameraMatrix& cm, const Eigen::Vector2d& px)
{
  const auto& in = cm.intrinsics;
  const Eigen::Vector3d d_cam(1.0, (in.center_px_x - px.x()) / in.focal_px_x,
                              (in.center_px_y - px.y()) / in.focal_px_y);
  return (cm.camera_to_ground.linear() * d_cam).normalized();
}

std::optional<Eigen::Vector2d> image_to_field(const CameraMatrix& cm, const Eigen::Vector2d& px, double plane_z_m)
{
  const Eigen::Vector3d d = pixel_ray(cm, px);
  const Eigen::Vector3d o = cm.camera_to_ground.translation();
  const double dz = plane_z_m - o.z();
  if (std::abs(d.z()) < 1e-12) return std::nullopt;
  const double t = dz / d.z();
  if (t <= 0) return std::nullopt;
  const Eigen::Vector3d p = o + t * d;
  return Eigen::Vector2d(p.x(), p.y());
}

std::optional<Eigen::Vector2d> field_to_image(const CameraMatrix& cm, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d c = cm.camera_to_ground.inverse() * p;
  if (c.x() <= 1e-9) return std::nullopt;
  const auto& in = cm.intrinsics;
  return Eigen::Vector2d(in.center_px_x - in.focal_px_x * c.y() / c.x(),
                         in.center_px_y - in.focal_px_y * c.z() / c.x());
}

std::optional<Eigen::Vector2d> field_to_image(const CameraMatrix& cm, const Eigen::Vector2d& p_ground)
{
  return field_to_image(cm, Eigen::Vector3d(p_ground.x(), p_ground.y(), 0.0));
}

bool in_image(const CameraMatrix& cm, const Eigen::Vector2d& px)
{
  return px.x() >= 0 && px.y() >= 0 && px.x() < cm.intrinsics.width && px.y() < cm.intrinsics.height;
}

std::optional<double> horizon_row(const CameraMatrix& cm, double u)
{
  // A camera ray (1, a, b) is horizontal in the ground frame when R.row(2) . (1, a, b) = 0.
  const Eigen::Matrix3d& r = cm.camera_to_ground.linear();
  const auto& in = cm.intrinsics;
  if (std::abs(r(2, 2)) < 1e-9) return std::nullopt;
  const double a = (in.center_px_x - u) / in.focal_px_x;
  const double b = -(r(2, 0) + r(2, 1) * a) / r(2, 2);
  return in.center_px_y - in.focal_px_y * b;
}

std::optional<double> horizon_row(const CameraMatrix& cm)
{
  return horizon_row(cm, cm.intrinsics.center_px_x);
}

double line_width_px(const CameraMatrix& cm, double v, double line_width_m, std::optional<double> u)
{
  // Ground distance covered by one pixel along the row at (u, v); the line's width divided by it.
  const double uc = u ? *u : cm.intrinsics.center_px_x;
  const auto a = image_to_field(cm, {uc - 0.5, v});
  const auto b = image_to_field(cm, {uc + 0.5, v});
  if (!a || !b) return 0.0;
  const double ds = (*a - *b).norm();
  if (ds <= 1e-12) return 0.0;
  return line_width_m / ds;
}

double upright_height_px(const CameraMatrix& cm, const Eigen::Vector2d& p, double length_m)
{
  const auto a = field_to_image(cm, Eigen::Vector3d(p.x(), p.y(), 0.0));
  const auto b = field_to_image(cm, Eigen::Vector3d(p.x(), p.y(), length_m));
  if (!a || !b) return 0.0;
  return (*a - *b).norm();
}

double normalize_angle(double a)
{
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

Eigen::Vector2d Pose2::to_field(const Eigen::Vector2d& r) const
{
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * r.x() - s * r.y(), y + s * r.x() + c * r.y()};
}

Eigen::Vector2d Pose2::to_robot(const Eigen::Vector2d& f) const
{
  const double c = std::cos(theta), s = std::sin(theta);
  const double dx = f.x() - x, dy = f.y() - y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Pose2 Pose2::operator*(const Pose2& rel) const
{
  const Eigen::Vector2d p = to_field({rel.x, rel.y});
  return {p.x(), p.y(), normalize_angle(theta + rel.theta)};
}

Pose2 Pose2::inverse() const
{
  const double c = std::cos(theta), s = std::sin(theta);
  return {-(c * x + s * y), -(-s * x + c * y), normalize_angle(-theta)};
}

}  // namespace naostack::geometry
