// obstacle_model node: one model of the obstacles around the robot from every sensor (paper §2):
// sonar clusters, visual foot points, foot bumpers and arm contact (measured against commanded
// shoulder pitch) join tracks that odometry moves as the robot walks; the tracks are published
// every publish_period_ms.
#pragma once

#include <memory>

#include "services/obstacle_model/obstacle_model.hpp"
#include "services/runtime/node.hpp"

namespace naostack::obstacle_model {

// The node's parameters: the model's (params_table(), same keys) and the node's own.
struct NodeParams {
  Params model;
  int publish_period_ms;  // nao/obstacle_model this often
};
const runtime::ParamTable<NodeParams>& node_table();

class ObstacleModelNode : public runtime::Node {
public:
  explicit ObstacleModelNode(runtime::NodeContext& ctx);

private:
  void on_sonar(const nao::UsObstacles& m);
  void on_vision(const nao::VisualObstacles& m);
  void on_sensors(const nao::SensorFrame& m);
  void on_command(const nao::JointCommand& m);
  void tick();

  NodeParams p_;
  ObstacleModel model_;
  BumperContact bumpers_;
  ArmContact arms_;
  runtime::Publication<nao::ObstacleModel>& pub_;
  std::unique_ptr<nao::ObstacleModel> out_ = std::make_unique<nao::ObstacleModel>();
  std::vector<Measurement> batch_;
};

}  // namespace naostack::obstacle_model
