#include "hal_nao/node.hpp"

#include <algorithm>
#include <stdexcept>

namespace naostack::hal_nao {

using runtime::ParamError;

namespace {

template <size_t N> std::array<float, N> float_array(const runtime::Params& p, const std::string& key)
{
  const auto v = p.get<std::vector<double>>(key);
  if (v.size() != N) {
    throw ParamError(p.origin(), key, "expected " + std::to_string(N) + " values, got " + std::to_string(v.size()));
  }
  std::array<float, N> a{};
  std::transform(v.begin(), v.end(), a.begin(), [](double d) { return static_cast<float>(d); });
  return a;
}

int64_t ms_to_ns(double ms)
{
  return static_cast<int64_t>(ms * 1e6);
}

}  // namespace

lola::BridgeConfig bridge_config_from(const runtime::Params& p)
{
  lola::BridgeConfig c;
  c.socket_path = p.get<std::string>("socket_path");
  const auto order = p.get<std::string>("battery_order");
  if (order == "charge,status,current,temperature") {
    c.battery_order = lola::BatteryOrder::ChargeStatusCurrentTemp;
  } else if (order == "charge,current,status,temperature") {
    c.battery_order = lola::BatteryOrder::ChargeCurrentStatusTemp;
  } else {
    throw ParamError(p.origin(), "battery_order",
                     "'" + order +
                         "': expected charge,status,current,temperature or charge,current,status,temperature");
  }
  c.cycle_ns = ms_to_ns(p.get<double>("cycle_ms"));
  c.lost_frame_gap_cycles = p.get<double>("lost_frame_gap_cycles");
  c.body_disconnect_ns = ms_to_ns(p.get<double>("body_disconnect_ms"));
  c.silence_reconnect_ns = ms_to_ns(p.get<double>("silence_reconnect_ms"));
  c.partial_frame_timeout_ns = ms_to_ns(p.get<double>("partial_frame_timeout_ms"));
  c.backoff_initial_ns = ms_to_ns(p.get<double>("backoff_initial_ms"));
  c.backoff_max_ns = ms_to_ns(p.get<double>("backoff_max_ms"));
  c.realtime_priority = p.get<int>("realtime_priority");
  c.cpu = p.get<int>("cycle_cpu");
  c.lock_memory = p.get<bool>("lock_memory");
  const int hold = p.get<int>("safety.hold_after_cycles");
  if (hold < 1) throw ParamError(p.origin(), "safety.hold_after_cycles", "must be at least 1");
  c.safety.hold_after_cycles = static_cast<uint32_t>(hold);
  c.safety.sit_after_s = p.get<double>("safety.sit_after_s");
  c.safety.sit_duration_s = p.get<double>("safety.sit_duration_s");
  c.safety.hold_stiffness = static_cast<float>(p.get<double>("safety.hold_stiffness"));
  c.safety.sit_stiffness = static_cast<float>(p.get<double>("safety.sit_stiffness"));
  c.safety.sit_pose = float_array<lola::kJointCount>(p, "safety.sit_pose_rad");
  c.safety.eye_rgb = float_array<3>(p, "safety.eye_rgb");
  if (c.cycle_ns <= 0) throw ParamError(p.origin(), "cycle_ms", "must be positive");
  if (c.safety.sit_after_s <= 0) throw ParamError(p.origin(), "safety.sit_after_s", "must be positive");
  if (c.backoff_initial_ns <= 0 || c.backoff_max_ns < c.backoff_initial_ns) {
    throw ParamError(p.origin(), "backoff_max_ms", "must be at least backoff_initial_ms (> 0)");
  }
  return c;
}

HalNode::HalNode(runtime::NodeContext& ctx) : Node(ctx)
{
  const auto config = bridge_config_from(params());
  const double status_period_s = param<double>("status_period_s");
  sensors_pub_ = &publish<nao::SensorFrame>(topics::sensors);
  status_pub_ = &publish<nao::HalStatus>(topics::hal_status);
  bridge_ = std::make_unique<lola::LolaBridge>(config, static_cast<lola::FrameSink*>(this));

  subscribe<nao::JointCommand>(topics::joint_command, [this](const nao::JointCommand& c) {
    lola::JointTargets t;
    t.position_rad = c.position_rad();
    t.stiffness = c.stiffness();
    t.sonar_enable = c.sonar_enable();
    bridge_->set_joint_targets(t);  // rejects (and counts) non-finite values
  });
  subscribe<nao::LedCommand>(topics::leds, [this](const nao::LedCommand& c) {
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
  every(std::chrono::nanoseconds(static_cast<int64_t>(status_period_s * 1e9)), [this] { publish_status(); });
  bridge_->start();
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
  sensors_pub_->publish(s);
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
  status_pub_->publish(s);
}

}  // namespace naostack::hal_nao
