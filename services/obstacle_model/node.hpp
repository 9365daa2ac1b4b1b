// obstacle_model node: one model of the obstacles around the robot from every sensor (paper §2).
//   inputs:  nao/us_obstacles (sonar clusters), nao/visual_obstacles (foot points), nao/sensors
//            (foot bumpers; measured shoulder pitch), nao/joint_command (commanded shoulder pitch
//            and stiffness), nao/odometry (moves the tracks as the robot walks); all realtime
//            except joint_command (control)
//   outputs: nao/obstacle_model (realtime, every publish_period_ms): tracked obstacles with
//            position, covariance, velocity when known, last-seen time and sources
//   params:  config/obstacle_model.yaml
#pragma once

#include <memory>

#include "services/obstacle_model/obstacle_model.hpp"
#include "services/runtime/node.hpp"

namespace naostack::obstacle_model {

class ObstacleModelNode : public runtime::Node {
public:
  explicit ObstacleModelNode(runtime::NodeContext& ctx);

private:
  void on_sonar(const nao::UsObstacles& m);
  void on_vision(const nao::VisualObstacles& m);
  void on_sensors(const nao::SensorFrame& m);
  void on_command(const nao::JointCommand& m);
  void tick();

  ObstacleModel model_;
  BumperContact bumpers_;
  ArmContact arms_;
  runtime::Publication<nao::ObstacleModel>& pub_;
  std::unique_ptr<nao::ObstacleModel> out_ = std::make_unique<nao::ObstacleModel>();
  std::vector<Measurement> batch_;
};

}  // namespace naostack::obstacle_model
