// health node: folds nao/sensors, nao/hal_status, nao/camera_status, nao/service_status,
// nao/logger_status and nao/launcher_status plus the robot's CPU temperature, load and memory into team/health at 1 Hz
// (paper §5.2).
//   inputs:  nao/sensors (sensors), nao/hal_status, nao/camera_status, nao/service_status,
//            nao/logger_status, nao/launcher_status (logging)
//   outputs: team/health (health: liveliness 3 s, lifespan 2 s), nao/leds (control, only when
//            leds.enabled)
//   params:  config/health.yaml
#pragma once

#include <string>

#include "services/health/health.hpp"
#include "services/runtime/node.hpp"

namespace naostack::health {

class HealthNode : public runtime::Node {
public:
  explicit HealthNode(runtime::NodeContext& ctx);

private:
  HealthConfig read_config();
  void tick();
  void show_on_leds(const nao::RobotHealth& h);

  SystemPaths paths_;  // before agg_: read_config() fills it while agg_ is constructed
  HealthAggregator agg_;
  runtime::Publication<nao::RobotHealth>& pub_;
  runtime::Publication<nao::LedCommand>* leds_ = nullptr;
  nao::RobotHealth msg_;
  std::string last_system_error_;
  uint64_t start_ns_ = runtime::now_ns();
};

}  // namespace naostack::health
