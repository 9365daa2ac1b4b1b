// The topic table of DESIGN.md §4: name, type and default QoS profile of every naostack topic,
// written once (NAOSTACK_TOPICS below). Each topic is a typed constant, topics::sensors is a
// Topic<nao::SensorFrame>: Node::publish(topics::sensors) and subscribe(topics::sensors, ...)
// take the type and the QoS profile from it, so a node cannot publish or subscribe a topic with
// another type (a compile error; test/compile checks it). Tools that choose the type at run time
// (naostack-topic, the logger) iterate `table`, and the runtime refuses a table topic created
// with another type name.
//
// This header needs no generated code (the types are only declared), so DDS-free code and the
// Cyclone DDS interop peer use the same table.
#pragma once

#include <string_view>

// X(id, topic name, type in module nao, QoS profile of config/qos/naostack.xml, what it is)
#define NAOSTACK_TOPICS(X)                                                                                            \
  X(sensors, "nao/sensors", SensorFrame, "sensors", "LoLA sensor frame, 83 Hz")                                       \
  X(joint_command, "nao/joint_command", JointCommand, "control", "joint targets for LoLA")                            \
  X(leds, "nao/leds", LedCommand, "control", "LED colours")                                                           \
  X(odometry, "nao/odometry", Odometry, "realtime", "odometry pose and speed")                                        \
  X(camera_upper, "nao/camera/upper", CameraImage, "image", "upper camera, 640x480 YUYV, 30 Hz")                      \
  X(camera_lower, "nao/camera/lower", CameraImage, "image", "lower camera, 640x480 YUYV, 30 Hz")                      \
  X(field_boundary, "nao/field_boundary", FieldBoundary, "realtime", "field boundary per image")                      \
  X(field_color, "nao/field_color", FieldColor, "realtime", "field-colour model per camera, 10 Hz each")              \
  X(visual_obstacles, "nao/visual_obstacles", VisualObstacles, "realtime", "obstacles seen in an image")              \
  X(us_obstacles, "nao/us_obstacles", UsObstacles, "realtime", "ultrasound obstacle clusters")                        \
  X(obstacle_model, "nao/obstacle_model", ObstacleModel, "realtime", "fused obstacles")                               \
  X(thumbnail, "nao/thumbnail", Thumbnail, "logging", "128x smaller image thumbnails")                                \
  X(logger_status, "nao/logger_status", LoggerStatus, "logging", "logger buffer and writer state, 1 Hz")              \
  X(hal_status, "nao/hal_status", HalStatus, "logging", "LoLA frame statistics, 1 Hz")                                \
  X(camera_status, "nao/camera_status", CameraStatus, "logging", "camera capture statistics (drops, restarts), 1 Hz") \
  X(service_status, "nao/service_status", ServiceStatus, "logging", "per-node rates and handler times, 1 Hz")         \
  X(health, "team/health", RobotHealth, "health", "robot health for the team laptop, 1 Hz")                           \
  X(game_state, "game/state", GameState, "latched", "GameController state")                                           \
  X(ground_truth, "sim/ground_truth", GroundTruth, "realtime", "simulator ground truth")                              \
  X(sim_fault, "sim/fault", SimFault, "control", "a fault for the simulator to inject (chaos runner, tests)")         \
  X(launcher_status, "nao/launcher_status", LauncherStatus, "logging",                                                \
    "launcher: supervised processes, restarts, 1 Hz")                                                                 \
  X(identity, "nao/identity", Identity, "latched", "the robot's team and player number, goalkeeper (issue 18)")       \
  X(identity_request, "team/identity_request", IdentityRequest, "latched", "laptop: change a robot's identity")       \
  X(team_messages, "nao/team_messages", TeamMessages, "logging", "teammates heard in SPL team messages, 1 Hz")

namespace nao {
#define NAOSTACK_DECLARE_TOPIC_TYPE(id, name, type, profile, what) class type;
NAOSTACK_TOPICS(NAOSTACK_DECLARE_TOPIC_TYPE)
#undef NAOSTACK_DECLARE_TOPIC_TYPE
}  // namespace nao

namespace naostack::topics {

// One topic: its name, its type (T, and T's DDS type name), its default QoS profile.
template <class T> struct Topic {
  using type = T;
  const char* name;
  const char* type_name;  // DDS type name, "nao::SensorFrame"
  const char* profile;    // QoS profile of config/qos/naostack.xml
  const char* what;
  // The name, where a topic is used as a string (tools, messages, comparisons).
  constexpr operator const char*() const { return name; }
};

#define NAOSTACK_DEFINE_TOPIC(id, topic, type, profile, what) \
  inline constexpr Topic<nao::type> id{topic, "nao::" #type, profile, what};
NAOSTACK_TOPICS(NAOSTACK_DEFINE_TOPIC)
#undef NAOSTACK_DEFINE_TOPIC

// The table without types, for tools that choose the type at run time.
struct TopicSpec {
  const char* name;
  const char* type;     // DDS type name
  const char* profile;  // QoS profile of config/qos/naostack.xml
  const char* what;
};

inline constexpr TopicSpec table[] = {
#define NAOSTACK_TOPIC_SPEC(id, topic, type, profile, what) {topic, "nao::" #type, profile, what},
    NAOSTACK_TOPICS(NAOSTACK_TOPIC_SPEC)
#undef NAOSTACK_TOPIC_SPEC
};

inline const TopicSpec* find(std::string_view name)
{
  for (const auto& t : table) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace naostack::topics
