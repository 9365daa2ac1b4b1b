// hal_nao node: the thin DDS side of the LoLA bridge (issue 3).
//   outputs: nao/sensors     (nao::SensorFrame, sensors)   every LoLA frame, from the cycle thread
//            nao/hal_status  (nao::HalStatus, logging)     1 Hz frame statistics for health
//   inputs:  nao/joint_command (nao::JointCommand, control) -> triple buffer -> cycle
//            nao/leds          (nao::LedCommand, control)   -> triple buffer -> cycle
//   params:  config/hal_nao.yaml (socket path, battery order, safety sequence, timing)
#pragma once

#include <memory>

#include "hal_nao/lola_bridge.hpp"
#include "services/runtime/node.hpp"

namespace naostack::hal_nao {

// Reads the bridge configuration from params (every key of config/hal_nao.yaml).
lola::BridgeConfig bridge_config_from(const runtime::Params& params);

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

  runtime::Publication<nao::SensorFrame>* sensors_pub_ = nullptr;
  runtime::Publication<nao::HalStatus>* status_pub_ = nullptr;
  std::unique_ptr<lola::LolaBridge> bridge_;
  nao::SensorFrame sample_;  // reused every frame: the cycle path allocates nothing
  nao::HalStatus status_;
  lola::LatencyHistogram::Window reply_window_;  // HalStatus latency: the last status period
};

}  // namespace naostack::hal_nao
