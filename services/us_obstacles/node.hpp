// us_obstacles node: the ultrasound obstacle grid (paper §2.1) on DDS. nao/sensors' sonar_m[0]
// (left-to-left) and sonar_m[1] (right-to-right) enter the grid every
// sonar.frames_per_measurement-th frame; nao/odometry shifts it; game/state clears it while this
// player is penalized. nao/us_obstacles carries the clusters after every entered measurement, and
// the grid snapshot every snapshot_period_ms. Inputs, outputs and parameters: the README (from
// naostack-node --describe us_obstacles).
#pragma once

#include <cstdint>
#include <string>

#include "services/runtime/node.hpp"
#include "services/us_obstacles/us_obstacles.hpp"

namespace naostack::us_obstacles {

// The node's parameters: the grid's (config_table(), same keys) and the node's own.
struct NodeParams {
  Config grid;
  int frames_per_measurement;  // one sonar measurement every this many nao/sensors frames
  int snapshot_period_ms;      // grid snapshot period, 0: none
};
const runtime::ParamTable<NodeParams>& node_table();

class UsObstaclesNode : public runtime::Node {
public:
  explicit UsObstaclesNode(runtime::NodeContext& ctx);

private:
  void on_sensors(const nao::SensorFrame& s);
  void on_game_state(const nao::GameState& g);

  NodeParams p_;
  UsObstacleModel model_;
  runtime::Publication<nao::UsObstacles>& pub_;
  nao::UsObstacles msg_;
  std::string errors_;
  uint64_t frames_ = 0;
  uint64_t snapshot_period_ns_ = 0;
  uint64_t last_snapshot_ns_ = 0;
};

}  // namespace naostack::us_obstacles
