// us_obstacles node: the ultrasound obstacle grid (paper §2.1) on DDS.
//   inputs:  nao/sensors (sensors): sonar_m[0] left-to-left, sonar_m[1] right-to-right, every
//            sonar.frames_per_measurement-th frame entered; nao/odometry (realtime): grid shift;
//            game/state (latched): cleared while this player is penalized
//   outputs: nao/us_obstacles (realtime): clusters after every entered measurement, with the
//            grid snapshot every snapshot_period_ms
//   params:  config/us_obstacles.yaml
#pragma once

#include <cstdint>
#include <string>

#include "services/runtime/node.hpp"
#include "services/us_obstacles/us_obstacles.hpp"

namespace naostack::us_obstacles {

// The library config from the node's parameters (also used by naostack-eval-us); throws
// runtime::ParamError naming the key.
Config config_from_params(const runtime::Params& params);

class UsObstaclesNode : public runtime::Node {
public:
  explicit UsObstaclesNode(runtime::NodeContext& ctx);

private:
  void on_sensors(const nao::SensorFrame& s);
  void on_game_state(const nao::GameState& g);

  UsObstacleModel model_;
  runtime::Publication<nao::UsObstacles>& pub_;
  nao::UsObstacles msg_;
  std::string errors_;
  int frames_per_measurement_ = 8;
  uint64_t frames_ = 0;
  uint64_t snapshot_period_ns_ = 0;
  uint64_t last_snapshot_ns_ = 0;
  int team_number_ = 0;
  int player_number_ = 0;
  uint64_t last_error_log_ns_ = 0;
};

}  // namespace naostack::us_obstacles
