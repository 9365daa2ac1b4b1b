#include "services/health/node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#ifndef NAOSTACK_GIT_HASH
#define NAOSTACK_GIT_HASH "unknown"
#endif

namespace naostack::health {

const runtime::ParamTable<NodeParams>& node_table()
{
  static const auto t = runtime::ParamTable<NodeParams>()
                            .nested("", &NodeParams::health, health_table())
                            .nested("system.", &NodeParams::system, system_table())
                            .number("period_s", &NodeParams::period_s, runtime::Limits{0.05, 10, true, false}, "s",
                                    "team/health period (DESIGN.md §4: 1 Hz)")
                            .flag("leds.enabled", &NodeParams::leds_enabled,
                                  "ears show the battery charge, eyes the warnings (sets every LED)");
  return t;
}

HealthConfig HealthNode::aggregator_config()
{
  HealthConfig c = p_.health;
  c.robot_name = robot();
  c.software_version = NAOSTACK_GIT_HASH;
  // The whole config folder this node was started from (its health.yaml's folder).
  c.config_hash = hash_config_dir(std::filesystem::path(params().origin()).parent_path().string());
  // The robot's processes share one security setting (robot.env): this node's stands for all.
  // Insecure where it matters: deployed --insecure, or reachable from the network without
  // security (a robot-local health node of the sim or a test is not).
  const char* lab = std::getenv("NAOSTACK_INSECURE");
  c.insecure = !participant().secure() && ((lab && std::string(lab) == "1") || participant().profile() != "loopback");
  return c;
}

HealthNode::HealthNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), agg_(aggregator_config()), pub_(publish(topics::health))
{
  if (p_.leds_enabled) leds_ = &publish(topics::leds);
  follow_identity([this] { agg_.set_identity(identity()); });
  subscribe(topics::sensors, [this](const nao::SensorFrame& s) { agg_.on_sensors(s, runtime::now_ns()); });
  subscribe(topics::hal_status, [this](const nao::HalStatus& s) { agg_.on_hal_status(s, runtime::now_ns()); });
  subscribe(topics::service_status,
            [this](const nao::ServiceStatus& s) { agg_.on_service_status(s, runtime::now_ns()); });
  subscribe(topics::logger_status, [this](const nao::LoggerStatus& s) { agg_.on_logger_status(s, runtime::now_ns()); });
  subscribe(topics::camera_status, [this](const nao::CameraStatus& s) { agg_.on_camera_status(s, runtime::now_ns()); });
  subscribe(topics::field_color, [this](const nao::FieldColor& m) { agg_.on_field_color(m, runtime::now_ns()); });
  subscribe(topics::launcher_status,
            [this](const nao::LauncherStatus& s) { agg_.on_launcher_status(s, runtime::now_ns()); });
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(p_.period_s * 1e9)), [this] { tick(); },
      "team/health (and nao/leds) from the newest inputs and the system files");
}

void HealthNode::tick()
{
  const auto sys = read_system(p_.system);
  if (sys.error != last_system_error_) {
    // Said once per change, not every second: a robot without a hwmon sensor keeps running.
    if (!sys.error.empty()) diag(runtime::Severity::warning, "system", sys.error);
    last_system_error_ = sys.error;
  }
  agg_.set_system(sys);
  const uint64_t now = runtime::now_ns();
  msg_.header().stamp_ns(now);
  agg_.make(msg_, now, (now - start_ns_) * 1e-9);
  pub_.publish(msg_);
  if (leds_) show_on_leds(msg_);
}

void HealthNode::show_on_leds(const nao::RobotHealth& h)
{
  // Ears: battery charge as lit segments (as NAOqi does); eyes: green fine, yellow warning, red
  // fallen/battery low/no sensors/a failed process. Only with leds.enabled: a LedCommand sets
  // every LED.
  nao::LedCommand c;
  const float charge = std::isfinite(h.battery_charge()) ? std::clamp(h.battery_charge(), 0.f, 1.f) : 0.f;
  const int lit = static_cast<int>(std::lround(charge * 10));
  for (int i = 0; i < 10; ++i) {
    c.l_ear()[i] = i < lit ? 1.f : 0.f;
    c.r_ear()[i] = i < lit ? 1.f : 0.f;
  }
  const uint32_t critical = nao::WARN_FALLEN | nao::WARN_BATTERY_LOW | nao::WARN_NO_SENSORS | nao::WARN_PROCESS_FAILED;
  float r = 0, g = 1;
  if (h.warnings() & critical) {
    r = 1;
    g = 0;
  } else if (h.warnings()) {
    r = 1;
    g = 1;
  }
  for (int i = 0; i < 8; ++i) {
    c.l_eye()[i] = c.r_eye()[i] = r;
    c.l_eye()[8 + i] = c.r_eye()[8 + i] = g;
    c.l_eye()[16 + i] = c.r_eye()[16 + i] = 0;
  }
  c.header().stamp_ns(runtime::now_ns());
  leds_->publish(c);
}

}  // namespace naostack::health
