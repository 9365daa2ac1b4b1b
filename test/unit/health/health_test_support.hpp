// Shared by the health library's unit tests: the real config/health.yaml and hand-built inputs.
#pragma once

#include <string>

#include "nao.h"
#include "services/health/health.hpp"
#include "services/runtime/params.hpp"

namespace naostack::health::test {

inline constexpr uint64_t kMs = 1000000ull;

// What the robot runs (config/health.yaml), with an identity to check (the node sets robot, player
// and team, version and hash) and hal's rate as the only rate topic (the tests report no camera node).
inline HealthConfig config()
{
  HealthConfig c =
      health_table().read(naostack::runtime::Params::load(naostack::runtime::config_dir() / "health.yaml"));
  c.robot_name = "nao21";
  c.software_version = "abc123";
  c.config_hash = "0123456789abcdef";
  c.thresholds.rate_topics = {"nao/sensors"};
  c.thresholds.rate_min_hz = {75.0};
  return c;
}

inline nao::SensorFrame frame(uint64_t stamp_ns)
{
  nao::SensorFrame s;
  s.header().stamp_ns(stamp_ns);
  s.battery_charge(0.8f);
  s.battery_current_a(-1.2f);
  s.battery_status(0.f);
  s.battery_temperature_c(31.f);
  for (size_t j = 0; j < nao::JOINT_COUNT; ++j) s.temperature_c()[j] = 30.f + static_cast<float>(j) * 0.1f;
  return s;
}

inline nao::ServiceStatus service(const std::string& name, const std::string& topic, bool output, float rate)
{
  nao::ServiceStatus s;
  s.service(name);
  s.robot("nao21");
  nao::TopicStats t;
  t.topic(topic);
  t.output(output);
  t.rate_hz(rate);
  t.count(100);
  t.handler_mean_us(12.5f);
  t.handler_max_us(40.f);
  s.topics().push_back(t);
  return s;
}

inline bool has_name(const nao::RobotHealth& h, const std::string& name)
{
  for (const auto& n : h.warning_names()) {
    if (n.to_string() == name) return true;
  }
  return false;
}

}  // namespace naostack::health::test
