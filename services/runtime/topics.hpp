// The topic table of DESIGN.md §4: name, type and default QoS profile of every naostack topic.
// Services use the names below; tools (naostack-topic, the logger) iterate the table.
#pragma once

#include <string_view>

namespace naostack::topics {

inline constexpr const char* sensors = "nao/sensors";
inline constexpr const char* joint_command = "nao/joint_command";
inline constexpr const char* leds = "nao/leds";
inline constexpr const char* odometry = "nao/odometry";
inline constexpr const char* camera_upper = "nao/camera/upper";
inline constexpr const char* camera_lower = "nao/camera/lower";
inline constexpr const char* field_boundary = "nao/field_boundary";
inline constexpr const char* visual_obstacles = "nao/visual_obstacles";
inline constexpr const char* us_obstacles = "nao/us_obstacles";
inline constexpr const char* obstacle_model = "nao/obstacle_model";
inline constexpr const char* thumbnail = "nao/thumbnail";
inline constexpr const char* logger_status = "nao/logger_status";
inline constexpr const char* hal_status = "nao/hal_status";
inline constexpr const char* camera_status = "nao/camera_status";
inline constexpr const char* service_status = "nao/service_status";
inline constexpr const char* health = "team/health";
inline constexpr const char* game_state = "game/state";
inline constexpr const char* ground_truth = "sim/ground_truth";
inline constexpr const char* launcher_status = "nao/launcher_status";

struct TopicSpec {
  const char* name;
  const char* type;     // DDS type name
  const char* profile;  // QoS profile of config/qos/naostack.xml
  const char* what;
};

inline constexpr TopicSpec table[] = {
    {sensors, "nao::SensorFrame", "sensors", "LoLA sensor frame, 83 Hz"},
    {joint_command, "nao::JointCommand", "control", "joint targets for LoLA"},
    {leds, "nao::LedCommand", "control", "LED colours"},
    {odometry, "nao::Odometry", "realtime", "odometry pose and speed"},
    {camera_upper, "nao::CameraImage", "image", "upper camera, 640x480 YUYV, 30 Hz"},
    {camera_lower, "nao::CameraImage", "image", "lower camera, 640x480 YUYV, 30 Hz"},
    {field_boundary, "nao::FieldBoundary", "realtime", "field boundary per image"},
    {visual_obstacles, "nao::VisualObstacles", "realtime", "obstacles seen in an image"},
    {us_obstacles, "nao::UsObstacles", "realtime", "ultrasound obstacle clusters"},
    {obstacle_model, "nao::ObstacleModel", "realtime", "fused obstacles"},
    {thumbnail, "nao::Thumbnail", "logging", "128x smaller image thumbnails"},
    {logger_status, "nao::LoggerStatus", "logging", "logger buffer and writer state, 1 Hz"},
    {hal_status, "nao::HalStatus", "logging", "LoLA frame statistics, 1 Hz"},
    {camera_status, "nao::CameraStatus", "logging", "camera capture statistics (drops, restarts), 1 Hz"},
    {service_status, "nao::ServiceStatus", "logging", "per-node rates and handler times, 1 Hz"},
    {health, "nao::RobotHealth", "health", "robot health for the team laptop, 1 Hz"},
    {game_state, "nao::GameState", "latched", "GameController state"},
    {ground_truth, "nao::GroundTruth", "realtime", "simulator ground truth"},
    {launcher_status, "nao::LauncherStatus", "logging", "launcher: supervised processes, restarts, 1 Hz"},
};

inline const TopicSpec* find(std::string_view name)
{
  for (const auto& t : table) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace naostack::topics
