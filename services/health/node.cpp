#include "services/health/node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#ifndef NAOSTACK_GIT_HASH
#define NAOSTACK_GIT_HASH "unknown"
#endif

namespace naostack::health {

HealthConfig HealthNode::read_config()
{
  HealthConfig c;
  c.robot_name = robot();
  const int player = param<int>("player_number");
  const int team = param<int>("team_number");
  if (player < 0 || player > 20 || team < 0 || team > 255) {
    throw runtime::ParamError(params().origin(), "player_number",
                              "player 0..20 and team 0..255, got " + std::to_string(player) + "/" +
                                  std::to_string(team));
  }
  c.player_number = static_cast<uint8_t>(player);
  c.team_number = static_cast<uint8_t>(team);
  c.software_version = NAOSTACK_GIT_HASH;
  // The whole config folder this node was started from (its health.yaml's folder).
  c.config_hash = hash_config_dir(std::filesystem::path(params().origin()).parent_path().string());
  // The robot's processes share one security setting (robot.env): this node's stands for all.
  // Insecure where it matters: deployed --insecure, or reachable from the network without
  // security (a robot-local health node of the sim or a test is not).
  const char* lab = std::getenv("NAOSTACK_INSECURE");
  c.insecure = !participant().secure() && ((lab && std::string(lab) == "1") || participant().profile() != "loopback");

  auto& t = c.thresholds;
  t.battery_low = param<double>("thresholds.battery_low");
  t.joint_hot_c = param<double>("thresholds.joint_hot_c");
  t.cpu_hot_c = param<double>("thresholds.cpu_hot_c");
  t.lost_frames_max = param<uint32_t>("thresholds.lost_frames_max");
  t.lost_frames_window_s = param<double>("thresholds.lost_frames_window_s");
  t.logger_fill_max = param<double>("thresholds.logger_fill_max");
  t.camera_dropped_max = param<uint32_t>("thresholds.camera_dropped_max");
  t.sensors_timeout_s = param<double>("thresholds.sensors_timeout_s");
  t.status_timeout_s = param<double>("thresholds.status_timeout_s");
  t.rate_topics = param<std::vector<std::string>>("thresholds.rate_topics");
  t.rate_min_hz = param<std::vector<double>>("thresholds.rate_min_hz");
  if (t.rate_topics.size() != t.rate_min_hz.size()) {
    throw runtime::ParamError(params().origin(), "thresholds.rate_min_hz",
                              "needs one minimum per entry of thresholds.rate_topics");
  }

  const std::string from = param<std::string>("battery.charging_from");
  if (from != "status" && from != "current") {
    throw runtime::ParamError(params().origin(), "battery.charging_from", "expected status or current, got " + from);
  }
  c.battery.charging_from_status = from == "status";
  c.battery.charging_status_mask = param<uint32_t>("battery.charging_status_mask");
  c.battery.charging_current_a = param<double>("battery.charging_current_a");

  c.fall.fallen_angle_rad = param<double>("fall.fallen_angle_rad");
  c.fall.upright_angle_rad = param<double>("fall.upright_angle_rad");
  c.fall.min_fallen_s = param<double>("fall.min_fallen_s");
  if (!(c.fall.upright_angle_rad < c.fall.fallen_angle_rad)) {
    throw runtime::ParamError(params().origin(), "fall.upright_angle_rad", "must be below fall.fallen_angle_rad");
  }

  c.launcher.restarts_max = param<uint32_t>("launcher.restarts_max");
  c.launcher.restarts_window_s = param<double>("launcher.restarts_window_s");
  c.launcher.timeout_s = param<double>("launcher.timeout_s");
  if (!(c.launcher.restarts_window_s >= 1 && c.launcher.restarts_window_s <= 3600)) {
    throw runtime::ParamError(params().origin(), "launcher.restarts_window_s",
                              "expected 1..3600 s, got " + std::to_string(c.launcher.restarts_window_s));
  }
  if (!(c.launcher.timeout_s >= 1.5 && c.launcher.timeout_s <= 60)) {
    // The launcher publishes at 1 Hz: a timeout below 1.5 s would call it lost between two statuses.
    throw runtime::ParamError(params().origin(), "launcher.timeout_s",
                              "expected 1.5..60 s, got " + std::to_string(c.launcher.timeout_s));
  }

  paths_.cpu_temperature = param<std::string>("system.cpu_temperature_path");
  paths_.cpu_temperature_scale = param<double>("system.cpu_temperature_scale");
  paths_.loadavg = param<std::string>("system.loadavg_path");
  paths_.meminfo = param<std::string>("system.meminfo_path");
  return c;
}

HealthNode::HealthNode(runtime::NodeContext& ctx)
    : Node(ctx), agg_(read_config()), pub_(publish<nao::RobotHealth>(topics::health))
{
  if (param<bool>("leds.enabled")) leds_ = &publish<nao::LedCommand>(topics::leds);
  const double period_s = param<double>("period_s");
  if (!(period_s > 0.05 && period_s <= 10)) {
    throw runtime::ParamError(params().origin(), "period_s", "expected 0.05..10 s, got " + std::to_string(period_s));
  }
  subscribe<nao::SensorFrame>(topics::sensors,
                              [this](const nao::SensorFrame& s) { agg_.on_sensors(s, runtime::now_ns()); });
  subscribe<nao::HalStatus>(topics::hal_status,
                            [this](const nao::HalStatus& s) { agg_.on_hal_status(s, runtime::now_ns()); });
  subscribe<nao::ServiceStatus>(topics::service_status,
                                [this](const nao::ServiceStatus& s) { agg_.on_service_status(s, runtime::now_ns()); });
  subscribe<nao::LoggerStatus>(topics::logger_status,
                               [this](const nao::LoggerStatus& s) { agg_.on_logger_status(s, runtime::now_ns()); });
  subscribe<nao::CameraStatus>(topics::camera_status,
                               [this](const nao::CameraStatus& s) { agg_.on_camera_status(s, runtime::now_ns()); });
  subscribe<nao::LauncherStatus>(topics::launcher_status, [this](const nao::LauncherStatus& s) {
    agg_.on_launcher_status(s, runtime::now_ns());
  });
  every(std::chrono::nanoseconds(static_cast<int64_t>(period_s * 1e9)), [this] { tick(); });
}

void HealthNode::tick()
{
  const auto sys = read_system(paths_);
  if (sys.error != last_system_error_) {
    // Said once per change, not every second: a robot without a hwmon sensor keeps running.
    if (!sys.error.empty()) std::cerr << "[health] " << sys.error << "\n";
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
