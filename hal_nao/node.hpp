// hal_nao node: the thin DDS side of the LoLA bridge (issue 3). It publishes every LoLA frame on
// nao/sensors from the cycle thread and frame statistics on nao/hal_status for health, and hands
// nao/joint_command and nao/leds to the cycle through triple buffers.
#pragma once

#include <memory>

#include "hal_nao/lola_bridge.hpp"
#include "services/runtime/node.hpp"

namespace naostack::hal_nao {

// The node's parameters: the bridge's (lola::bridge_table(), same keys) and the node's own.
struct NodeParams {
  lola::BridgeConfig bridge;
  double status_period_s;  // nao/hal_status period
};
const runtime::ParamTable<NodeParams>& node_table();

class HalNode : public runtime::Node, private lola::FrameSink {
public:
  explicit HalNode(runtime::NodeContext& ctx);
  ~HalNode() override;

  lola::LolaBridge& bridge() { return *bridge_; }

protected:
  void on_shutdown() override;

private:
  void on_frame(const lola::SensorFrame& frame, uint64_t receive_ns, uint64_t seq) override;
  void publish_status();

  NodeParams p_;
  runtime::Publication<nao::SensorFrame>& sensors_pub_;
  runtime::Publication<nao::HalStatus>& status_pub_;
  std::unique_ptr<lola::LolaBridge> bridge_;  // none while describing()
  nao::SensorFrame sample_;                   // reused every frame: the cycle path allocates nothing
  nao::HalStatus status_;
  lola::LatencyHistogram::Window reply_window_;  // HalStatus latency: the last status period
};

}  // namespace naostack::hal_nao
