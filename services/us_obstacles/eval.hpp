// Offline evaluation of the ultrasound obstacle grid over a sim scenario (no DDS): the sim world
// gives our robot's pose (used as odometry), the other robots and goal posts (ground truth) and
// the sonar distances of the two LoLA cones, one sonar update every 8 LoLA frames.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "services/us_obstacles/us_obstacles.hpp"
#include "sim/world/world.hpp"

namespace naostack::us_obstacles {

struct EvalOptions {
  double match_m = 0.3;    // a reported obstacle this close to a true one is that one
  double duration_s = -1;  // < 0: the scenario's duration
  // What the robot runs, from the config files (evaluate() refuses them unset):
  int frames_per_measurement = 0;  // LoLA frames (12 ms) per sonar update: us_obstacles' sonar.frames_per_measurement
  sim::SonarConfig sonar{};        // the simulated sonar: config/sim.yaml sonar.* (sim::sim_sonar)
};

struct ObstacleEval {
  uint32_t id = 0;
  std::string kind;    // "robot" or "post"
  double heard_s = 0;  // time it was the nearest echo of at least one cone
  bool detected = false;
  double detection_delay_s = -1;  // first heard -> first matched
  double median_error_m = -1;     // over updates it was heard and matched, after detection
  double p90_error_m = -1;
  double matched_fraction = 0;      // of the updates it was heard, after detection
  double kept_after_leaving_s = 0;  // longest time it stayed matched after it was last heard
  bool kept_at_end = false;         // still matched, unheard, when the scenario ended
};

struct EvalResult {
  std::string scenario;
  double duration_s = 0;
  int updates = 0;
  std::vector<ObstacleEval> obstacles;  // every ground-truth obstacle that was heard
  double false_per_min = 0;             // appearances of reported obstacles matching nothing, per minute
  double mean_false = 0;                // unmatched reported obstacles per update
  double median_reported = 0;           // reported obstacles per update
  double median_error_m = -1;           // over every obstacle's matched, heard updates
  uint64_t tilted = 0;                  // measurements not entered: torso beyond max_tilt_rad
  uint64_t floor_echoes = 0;            // echoes entered as the floor
  uint64_t arm_echoes = 0;              // echoes ignored as the own arms
  std::string to_json() const;
};

EvalResult evaluate(const sim::Scenario& scenario, const Config& config, const EvalOptions& options = {});

}  // namespace naostack::us_obstacles
