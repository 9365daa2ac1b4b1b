// The camera pose of an image that comes without one (a PNG/JPEG from disk): read from a pose
// file, given on the command line, or the documented fallback. Shared by naostack-perceive and
// naostack-eval-real so both read pose files and fall back the same way. No DDS.
//
// Pose file (YAML; JSON is YAML too), angles in rad as LoLA reports them:
//     head_yaw: 0.0          # HeadYaw joint
//     head_pitch: 0.35       # HeadPitch joint, positive looks down
//     torso_angle_x: 0.0     # LoLA Angles[0] (roll)
//     torso_angle_y: 0.02    # LoLA Angles[1] (pitch)
//     x: -1.5                # optional, all three or none: the robot's place on the field
//     y: 0.8                 #   (field frame, m, origin at the centre, x towards the opponent goal)
//     heading: 0.3           #   (rad)
// Every other key is an error (a misspelt key would otherwise be silently 0).
//
// Fallback (no pose at all): the standing robot (geometry::standing_joint_angles(), torso
// upright), head yaw 0, and the smallest head pitch >= 0 that puts the horizon at least
// kFallbackHorizonMarginPx above the image's top row in every column. The detectors scan only
// below the horizon, so this scans the whole image height: an unknown pose never clips the
// field boundary. Distances derived from it (the far penalty, obstacle sizes) are guesses.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "services/common/geometry/geometry.hpp"

namespace naostack::perceive {

struct CameraPose {
  double head_yaw_rad = 0;
  double head_pitch_rad = 0;
  double torso_angle_x_rad = 0;
  double torso_angle_y_rad = 0;
  std::optional<geometry::Pose2> field_place;  // where the robot stands, when known
};

// How the pose of an image was obtained (printed as "pose": "file" | "options" | "fallback").
enum class PoseSource { File, Options, Fallback };
const char* to_string(PoseSource s);

inline constexpr double kFallbackHorizonMarginPx = 8.0;

// Reads a pose file. Throws std::runtime_error naming the file and the key (missing, unknown,
// not a number, place incomplete) or the YAML error.
CameraPose read_pose_file(const std::filesystem::path& path);

// The fallback pose for this camera and image size (see above).
CameraPose fallback_pose(geometry::CameraId cam, int width, int height);

// Camera matrix of a pose: the standing robot's legs, the pose's head and torso angles.
geometry::CameraMatrix camera_matrix(const CameraPose& pose, geometry::CameraId cam, int width, int height);
// The same on a calibrated robot (its config/robots/<robot>/camera.yaml, geometry::read_calibration).
geometry::CameraMatrix camera_matrix(const CameraPose& pose, geometry::CameraId cam, int width, int height,
                                     const geometry::ExtrinsicCalibration& calibration);

// One JSON object with the pose's angles (and place when known), for tool output.
std::string pose_json(const CameraPose& pose, PoseSource source);

}  // namespace naostack::perceive
