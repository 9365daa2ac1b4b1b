#include "hal_nao/node.hpp"

namespace naostack::hal_nao {

const runtime::ParamTable<NodeParams>& node_table()
{
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::bridge, lola::bridge_table())
          .number("status_period_s", &NodeParams::status_period_s, runtime::above(0), "s", "nao/hal_status period");
  return t;
}

HalNode::HalNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), sensors_pub_(publish(topics::sensors)),
      status_pub_(publish(topics::hal_status))
{
  // Describing: no bridge (it locks memory, opens LoLA's socket and starts the cycle thread).
  if (!describing()) bridge_ = std::make_unique<lola::LolaBridge>(p_.bridge, static_cast<lola::FrameSink*>(this));

  subscribe(topics::joint_command, [this](const nao::JointCommand& c) {
    if (!bridge_) return;
    lola::JointTargets t;
    t.position_rad = c.position_rad();
    t.stiffness = c.stiffness();
    t.sonar_enable = c.sonar_enable();
    bridge_->set_joint_targets(t);  // rejects (and counts) non-finite values
  });
  subscribe(topics::leds, [this](const nao::LedCommand& c) {
    if (!bridge_) return;
    lola::ActuatorCommand a;
    a.chest = c.chest();
    a.l_ear = c.l_ear();
    a.r_ear = c.r_ear();
    a.l_eye = c.l_eye();
    a.r_eye = c.r_eye();
    a.l_foot = c.l_foot();
    a.r_foot = c.r_foot();
    a.skull = c.skull();
    bridge_->set_leds(a);
  });
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(p_.status_period_s * 1e9)), [this] { publish_status(); },
      "nao/hal_status: the bridge's frame statistics");
  if (bridge_) bridge_->start();
}

HalNode::~HalNode()
{
  on_shutdown();
}

void HalNode::on_shutdown()
{
  if (bridge_) bridge_->stop();
}

void HalNode::on_frame(const lola::SensorFrame& f, uint64_t receive_ns, uint64_t)
{
  auto& s = sample_;
  s.header().stamp_ns(receive_ns);  // the robot clock of this frame (DESIGN §4)
  s.position_rad(f.position_rad);
  s.stiffness(f.stiffness);
  s.temperature_c(f.temperature_c);
  s.current_a(f.current_a);
  s.status(f.status);
  s.battery_charge(f.battery_charge);
  s.battery_current_a(f.battery_current_a);
  s.battery_status(f.battery_status);
  s.battery_temperature_c(f.battery_temperature_c);
  s.accelerometer_mps2(f.accelerometer_mps2);
  s.gyroscope_radps(f.gyroscope_radps);
  s.angles_rad(f.angles_rad);
  s.sonar_m(f.sonar_m);
  s.fsr_kg(f.fsr_kg);
  s.touch(f.touch);
  s.body_id(f.body_id.chars.data());
  s.body_version(f.body_version.chars.data());
  s.head_id(f.head_id.chars.data());
  s.head_version(f.head_version.chars.data());
  s.receive_ns(receive_ns);
  // Best effort, keep last 1: write() does not wait for readers.
  sensors_pub_.publish(s);
}

void HalNode::publish_status()
{
  const auto st = bridge_->stats();
  auto& s = status_;
  s.header().stamp_ns(0);
  s.connected(st.connected);
  s.frames(st.frames);
  s.lost_frames(st.lost_frames);
  s.body_disconnects(st.body_disconnects);
  s.decode_errors(st.decode_errors);
  s.reconnects(st.reconnects);
  s.missed_replies(st.missed_replies);
  double p50 = 0, p99 = 0;
  bridge_->reply_latency().window_percentiles(reply_window_, p50, p99);
  s.reply_latency_p50_us(static_cast<float>(p50));
  s.reply_latency_p99_us(static_cast<float>(p99));
  s.safety_state(static_cast<uint8_t>(st.safety_state));
  s.last_error(st.last_error.substr(0, 128).c_str());
  status_pub_.publish(s);
}

}  // namespace naostack::hal_nao
