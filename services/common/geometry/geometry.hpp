// naostack geometry: NAO V6 kinematics, the camera matrix (pose of a camera relative to the ground
// under the robot) from head joint and torso angles, and image <-> field projection.
// One implementation, used by the sim renderer, the camera service and perception alike.
// Plain C++ on Eigen; no DDS.
//
// Frames (STYLE.md "Names and units"):
//   ground / robot frame: origin on the ground below the torso origin, x forward, y left, z up, m.
//   camera frame (B-Human convention): x along the optical axis, y left, z up.
//   image: u (x) right, v (y) down, pixels; pixel (u, v) is a continuous coordinate, the centre of
//   the pixel in column c, row r is (c + 0.5, r + 0.5).
// This header's API is stable: add, don't change (other services build on it).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Geometry>

namespace naostack::geometry {

// LoLA joint order (DESIGN.md §6). Index the 25-element joint arrays with these, never by number.
enum Joint : int {
  HeadYaw = 0,
  HeadPitch,
  LShoulderPitch,
  LShoulderRoll,
  LElbowYaw,
  LElbowRoll,
  LWristYaw,
  LHipYawPitch,
  LHipRoll,
  LHipPitch,
  LKneePitch,
  LAnklePitch,
  LAnkleRoll,
  RHipRoll,
  RHipPitch,
  RKneePitch,
  RAnklePitch,
  RAnkleRoll,
  RShoulderPitch,
  RShoulderRoll,
  RElbowYaw,
  RElbowRoll,
  RWristYaw,
  LHand,
  RHand,
  JointCount
};
using JointAngles = std::array<float, JointCount>;

enum class CameraId : uint8_t { Upper = 0, Lower = 1 };

// NAO V6 body dimensions in metres (Aldebaran documentation; camera poses from DESIGN.md §6).
struct RobotDimensions {
  double neck_offset_z = 0.1265;  // HeadYaw axis above the torso origin
  double hip_offset_y = 0.050;    // hip joints left/right of the torso origin
  double hip_offset_z = 0.085;    // hip joints below the torso origin
  double thigh_length = 0.100;
  double tibia_length = 0.1029;
  double foot_height = 0.04519;  // ankle axis above the sole
  // Cameras in the head frame (origin on the HeadPitch axis).
  double upper_camera_x = 0.05871, upper_camera_z = 0.06364,
         upper_camera_pitch_rad = 1.2 * 3.14159265358979323846 / 180;
  double lower_camera_x = 0.05071, lower_camera_z = 0.01774,
         lower_camera_pitch_rad = 39.7 * 3.14159265358979323846 / 180;
};
const RobotDimensions& nao_v6();

// Pinhole intrinsics. NAO V6 opening angles about 56.3 x 43.7 deg (DESIGN.md §6).
struct Intrinsics {
  double focal_px_x = 0, focal_px_y = 0;  // pixels
  double center_px_x = 0, center_px_y = 0;
  int width = 0, height = 0;
  // NAO V6 camera at a resolution (640x480 or 1280x960): focal lengths from the opening angles.
  static Intrinsics nao_v6(int width = 640, int height = 480);
};

// Pose of one camera relative to the ground under the robot, plus its intrinsics.
struct CameraMatrix {
  Eigen::Isometry3d camera_to_ground = Eigen::Isometry3d::Identity();
  Intrinsics intrinsics = Intrinsics::nao_v6();
  bool valid = true;

  Eigen::Vector3d position() const { return camera_to_ground.translation(); }
  double height_m() const { return camera_to_ground.translation().z(); }
};

// Rotations about the axes (right-handed; positive pitch tilts x towards -z, i.e. looks down).
Eigen::Matrix3d rot_x(double a);
Eigen::Matrix3d rot_y(double a);
Eigen::Matrix3d rot_z(double a);

// Chain pieces, exposed for tests and the sim.
Eigen::Isometry3d head_to_torso(double head_yaw_rad, double head_pitch_rad, const RobotDimensions& d = nao_v6());
Eigen::Isometry3d camera_to_head(CameraId cam, const RobotDimensions& d = nao_v6());
// Pose of the left (left = true) or right sole in the torso frame from the leg joints.
Eigen::Isometry3d sole_to_torso(const JointAngles& joints, bool left, const RobotDimensions& d = nao_v6());
// Torso orientation relative to gravity from the IMU's torso angles (LoLA Angles: X roll, Y pitch).
Eigen::Matrix3d torso_rotation(double angle_x_rad, double angle_y_rad);
// Height of the torso origin above the ground: the lower sole of the two legs touches the ground.
double torso_height_m(const JointAngles& joints, double angle_x_rad, double angle_y_rad,
                      const RobotDimensions& d = nao_v6());

// Per-robot extrinsic calibration (issue 17): what one NAO's cameras and IMU differ from the
// nominal model by. Each camera's correction is a small rotation in the camera frame, applied
// after its nominal mounting (camera_to_head): R = R_mount * rot_z(yaw) * rot_y(pitch) * rot_x(roll)
// (pitch positive looks further down, roll about the optical axis, yaw positive turns left). The
// body correction is added to the IMU's torso angles (a torso or IMU that is tilted against the
// model: it moves both cameras alike, and the torso height with them). Values are read from
// config/camera.yaml `calibration.*` (a robot's overlay config/robots/<robot>/camera.yaml sets
// them; without one they are zero) through camera_calibration_table(), and fitted by
// naostack-calibrate (tools/calibrate).
struct CameraCorrection {
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
};
struct ExtrinsicCalibration {
  CameraCorrection upper, lower;
  double body_roll_rad = 0;   // added to the torso angle X (LoLA Angles[0])
  double body_pitch_rad = 0;  // added to the torso angle Y (LoLA Angles[1])
  const CameraCorrection& camera(CameraId c) const { return c == CameraId::Upper ? upper : lower; }
  CameraCorrection& camera(CameraId c) { return c == CameraId::Upper ? upper : lower; }
};
// camera_to_head with a camera's correction applied.
Eigen::Isometry3d camera_to_head(CameraId cam, const CameraCorrection& correction, const RobotDimensions& d = nao_v6());

// Camera matrix from the head joint angles, the torso angles and the torso height (§ "camera
// matrix": the pose of each camera relative to the ground, computed from the joint angles).
CameraMatrix camera_matrix(CameraId cam, double head_yaw_rad, double head_pitch_rad, double torso_angle_x_rad,
                           double torso_angle_y_rad, double torso_height_m,
                           const Intrinsics& intr = Intrinsics::nao_v6(), const RobotDimensions& d = nao_v6());
// Same, with the torso height from the leg kinematics of a full joint array.
CameraMatrix camera_matrix(CameraId cam, const JointAngles& joints, double torso_angle_x_rad, double torso_angle_y_rad,
                           const Intrinsics& intr = Intrinsics::nao_v6(), const RobotDimensions& d = nao_v6());
// The camera matrix of a calibrated robot: the one function every camera matrix on the robot
// comes from (the two above are it with a zero calibration). The body correction is added to the
// torso angles before the torso height and the camera pose are computed.
CameraMatrix camera_matrix(CameraId cam, const JointAngles& joints, double torso_angle_x_rad, double torso_angle_y_rad,
                           const ExtrinsicCalibration& calibration, const Intrinsics& intr = Intrinsics::nao_v6(),
                           const RobotDimensions& d = nao_v6());

// Default standing pose (knees bent as in the walking stand, arms hanging, head straight) and its
// camera matrices: the pose used when an image comes without one.
JointAngles standing_joint_angles();
CameraMatrix standing_camera_matrix(CameraId cam, double head_yaw_rad = 0, double head_pitch_rad = 0,
                                    const Intrinsics& intr = Intrinsics::nao_v6());

// Ray of a pixel in the ground frame (unit direction; origin is the camera position).
Eigen::Vector3d pixel_ray(const CameraMatrix& cm, const Eigen::Vector2d& px);
// Pixel -> point on the horizontal plane z = plane_z_m (ground: 0), robot-relative x, y.
// nullopt when the ray does not hit the plane in front of the camera (at or above the horizon).
std::optional<Eigen::Vector2d> image_to_field(const CameraMatrix& cm, const Eigen::Vector2d& px,
                                              double plane_z_m = 0.0);
// Point in the ground frame -> pixel; nullopt when it is behind the camera. The pixel may lie
// outside the image; use in_image() to check.
std::optional<Eigen::Vector2d> field_to_image(const CameraMatrix& cm, const Eigen::Vector3d& p);
std::optional<Eigen::Vector2d> field_to_image(const CameraMatrix& cm, const Eigen::Vector2d& p_ground);
bool in_image(const CameraMatrix& cm, const Eigen::Vector2d& px);

// Row (continuous v) of the horizon at column u: points above it never hit the ground. May be
// outside [0, height). nullopt if the horizon does not cross this column (camera looking
// straight up/down). Camera roll makes it depend on u.
std::optional<double> horizon_row(const CameraMatrix& cm, double u);
// Horizon at the image centre column.
std::optional<double> horizon_row(const CameraMatrix& cm);

// Width in pixels of a field line of line_width_m (SPL: 50 mm) lying on the ground at image row v
// (at column u, default image centre), measured along the image row; 0 at or above the horizon.
// The vision's cross neighbourhood uses it (§ obstacle detection: 2n with n the line width).
double line_width_px(const CameraMatrix& cm, double v, double line_width_m = 0.05, std::optional<double> u = {});
// Size in pixels of an upright length_m at ground point p (its image height).
double upright_height_px(const CameraMatrix& cm, const Eigen::Vector2d& p_ground, double length_m);

// Planar pose (robot on the field): position and heading.
struct Pose2 {
  double x = 0, y = 0, theta = 0;
  Eigen::Vector2d to_field(const Eigen::Vector2d& robot_point) const;  // robot-relative -> field
  Eigen::Vector2d to_robot(const Eigen::Vector2d& field_point) const;  // field -> robot-relative
  Pose2 operator*(const Pose2& rel) const;                             // compose: this then rel
  Pose2 inverse() const;
};
double normalize_angle(double a);  // to [-pi, pi)

// Conversion to/from the nao::CameraMatrix message without depending on the IDL here: Msg is any
// type with the generated accessors (rotation(), translation_m(), focal_px_x(), ...).
template <class Msg> void to_msg(const CameraMatrix& cm, Msg& m)
{
  const Eigen::Matrix3d r = cm.camera_to_ground.rotation();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.rotation()[static_cast<size_t>(i * 3 + j)] = static_cast<float>(r(i, j));
  for (int i = 0; i < 3; ++i)
    m.translation_m()[static_cast<size_t>(i)] = static_cast<float>(cm.camera_to_ground.translation()(i));
  m.focal_px_x(static_cast<float>(cm.intrinsics.focal_px_x));
  m.focal_px_y(static_cast<float>(cm.intrinsics.focal_px_y));
  m.center_px_x(static_cast<float>(cm.intrinsics.center_px_x));
  m.center_px_y(static_cast<float>(cm.intrinsics.center_px_y));
  m.valid(cm.valid);
}
// width/height are not in the message; pass the image's.
template <class Msg> CameraMatrix from_msg(const Msg& m, int width = 640, int height = 480)
{
  CameraMatrix cm;
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m.rotation()[static_cast<size_t>(i * 3 + j)];
  cm.camera_to_ground = Eigen::Isometry3d::Identity();
  cm.camera_to_ground.linear() = r;
  cm.camera_to_ground.translation() = Eigen::Vector3d(m.translation_m()[0], m.translation_m()[1], m.translation_m()[2]);
  cm.intrinsics.focal_px_x = m.focal_px_x();
  cm.intrinsics.focal_px_y = m.focal_px_y();
  cm.intrinsics.center_px_x = m.center_px_x();
  cm.intrinsics.center_px_y = m.center_px_y();
  cm.intrinsics.width = width;
  cm.intrinsics.height = height;
  cm.valid = m.valid();
  return cm;
}

}  // namespace naostack::geometry
