// health node: folds the robot's sensor frames, the hal, camera, logger, launcher and service
// statuses, and its CPU temperature, load and memory into team/health every period_s for the team
// laptop (paper §5.2), and with leds.enabled shows battery and warnings on the robot's LEDs.
#pragma once

#include <string>

#include "services/health/health.hpp"
#include "services/runtime/node.hpp"

namespace naostack::health {

// The node's parameters: the aggregator's (health_table(), same keys), the system files and the
// node's own.
struct NodeParams {
  HealthConfig health;
  SystemPaths system;
  double period_s;    // team/health period
  bool leds_enabled;  // ears show the battery, eyes the warnings
};
const runtime::ParamTable<NodeParams>& node_table();

class HealthNode : public runtime::Node {
public:
  explicit HealthNode(runtime::NodeContext& ctx);

private:
  HealthConfig aggregator_config();
  void tick();
  void show_on_leds(const nao::RobotHealth& h);

  NodeParams p_;  // before agg_, which is built from it
  HealthAggregator agg_;
  runtime::Publication<nao::RobotHealth>& pub_;
  runtime::Publication<nao::LedCommand>* leds_ = nullptr;
  nao::RobotHealth msg_;
  std::string last_system_error_;
  uint64_t start_ns_ = runtime::now_ns();
};

}  // namespace naostack::health
