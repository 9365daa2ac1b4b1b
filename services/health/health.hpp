// Robot health (paper §5.2): everything the team needs to see on the laptop to replace a robot
// before it fails — battery, joint and CPU temperatures, frame rates of the services, LoLA frame
// losses, logger state, falls, process restarts, software and config version — folded into one
// nao::RobotHealth.
//
// Plain C++ on the generated topic structs; no DDS here (the node in node.hpp is the wrapper).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "nao.h"
#include "services/runtime/param_table.hpp"
#include "services/runtime/robot_identity.hpp"

namespace naostack::health {

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---- falls ---------------------------------------------------------------------------------

// Keys, limits, units and meaning: fall_table(); values: config/health.yaml (fall.*).
struct FallParams {
  double fallen_angle_rad;   // torso tilt (X or Y) beyond which the robot is lying
  double upright_angle_rad;  // tilt below which it counts as up again
  double min_fallen_s;       // tilt must last this long: a kick's lean is not a fall
};
const runtime::ParamTable<FallParams>& fall_table();

// Counts falls from the torso angles of nao/sensors (paper §5.2: "statistics about which robot has
// fallen how many times"). A fall is counted once when the tilt stays beyond fallen_angle for
// min_fallen_s; the next one only after the robot was upright again (hysteresis).
class FallDetector {
public:
  explicit FallDetector(const FallParams& p) : p_(p) {}
  // True when this frame completed a new fall. NaN angles leave the state unchanged.
  bool update(float angle_x_rad, float angle_y_rad, uint64_t stamp_ns);
  bool fallen() const { return fallen_; }
  uint32_t falls() const { return falls_; }

private:
  FallParams p_;
  bool fallen_ = false;
  bool tilted_ = false;
  uint64_t tilt_since_ns_ = 0;
  uint32_t falls_ = 0;
};

// ---- the launcher's processes -----------------------------------------------------------------

// Keys, limits, units and meaning: launcher_table(); values: config/health.yaml (launcher.*).
struct LauncherParams {
  uint32_t restarts_max;     // more restarts (all processes together) within the window: restarts
  double restarts_window_s;  // the window; the launcher's own restart limit is 5 in 60 s
  double timeout_s;          // a launcher silent this long: launcher_lost, process states unknown
};
const runtime::ParamTable<LauncherParams>& launcher_table();

// Folds nao/launcher_status (deploy/, 1 Hz) into the health of the robot: a process that crash-loops
// or reached the restart limit must not look healthy on the laptop (paper §5.2: see a problem
// before the robot underperforms). Restarts are counted from the launcher's per-process counters
// as health sees them grow: the first status is the baseline (when its restarts happened is not
// known), a counter that became smaller or a status number (header.seq) that went down means the
// launcher started again and counts from 0 (what it counts now happened since, never a negative
// count). Without any status nothing warns.
class LauncherWatch {
public:
  // Throws std::invalid_argument naming the key when p is outside launcher_table()'s limits.
  explicit LauncherWatch(const LauncherParams& p);
  void update(const nao::LauncherStatus& s, uint64_t now_ns);
  // Fills the launcher fields of out for the moment now_ns and returns its warning bits
  // (WARN_RESTARTS, WARN_PROCESS_FAILED, WARN_LAUNCHER_LOST).
  uint32_t fill(nao::RobotHealth& out, uint64_t now_ns);

  bool seen() const { return seen_; }
  uint32_t restarts() const { return total_; }
  // Restarts health saw happen within the window that ends at now_ns.
  uint32_t restarts_in_window(uint64_t now_ns);

private:
  struct Restart {
    uint64_t ns;
    uint32_t count;
  };
  static constexpr size_t kMaxRestartSamples = 256;
  LauncherParams p_;
  bool seen_ = false;
  uint64_t seen_ns_ = 0;
  uint32_t last_seq_ = 0;  // header.seq of the last status
  uint32_t total_ = 0;
  bool failed_ = false;
  std::map<std::string, uint32_t> counters_;  // process name -> its restart counter last seen
  std::vector<Restart> restarts_;             // oldest first, at most one per status
  struct NotReady {
    std::string name;
    uint8_t state;
  };
  std::vector<NotReady> not_ready_;
};

// ---- system (CPU temperature, load, memory) ------------------------------------------------

// Keys, limits, units and meaning: system_table(); values: config/health.yaml (system.*).
struct SystemPaths {
  std::string cpu_temperature;   // /sys/class/thermal/thermal_zone0/temp or a hwmon temp*_input
  double cpu_temperature_scale;  // sysfs gives millidegrees Celsius
  std::string loadavg;
  std::string meminfo;
};
const runtime::ParamTable<SystemPaths>& system_table();

struct SystemSample {
  float cpu_temperature_c = kNaN;
  float load_1min = kNaN;
  float memory_used_mb = kNaN;
  float memory_total_mb = kNaN;
  std::string error;  // what could not be read, and where; empty when everything was read
};

// Parsers of the kernel's text formats; NaN (and false) for text they cannot read.
float parse_thermal(const std::string& text, double scale);
float parse_loadavg(const std::string& text);
bool parse_meminfo(const std::string& text, float& used_mb, float& total_mb);
// Reads all three files; a missing or malformed file leaves its values NaN and names it in error.
SystemSample read_system(const SystemPaths& paths);

// ---- configuration hash ----------------------------------------------------------------------

// FNV-1a 64 of every regular file under dir (sorted relative paths and contents), 16 hex digits:
// the same hash on two robots means the same deployed configuration (paper §5.1).
std::string hash_config_dir(const std::string& dir);

// ---- the aggregator ------------------------------------------------------------------------

// The recent values of a counter that only grows (one per status, at most 120 kept): how much it
// grew within a window. A value below the last one means its publisher started again: the history
// before it is dropped.
class CounterWindow {
public:
  CounterWindow() { samples_.reserve(128); }
  void add(uint64_t ns, uint64_t value);
  // Growth from the newest sample at least window_ns old (or the oldest kept) to the newest.
  uint64_t growth(uint64_t now_ns, uint64_t window_ns) const;

private:
  struct Sample {
    uint64_t ns;
    uint64_t value;
  };
  std::vector<Sample> samples_;
};

// Keys, limits, units and meaning: thresholds_table(); values: config/health.yaml (thresholds.*).
struct Thresholds {
  double battery_low;           // charge 0..1 below which (not charging) battery_low
  double joint_hot_c;           // any joint at or above this: joint_hot
  double cpu_hot_c;             // CPU at or above this: cpu_hot
  uint64_t lost_frames_max;     // more lost frames (or any body disconnect) within ...
  double lost_frames_window_s;  // ... this window: lost_frames
  uint64_t camera_dropped_max;  // more camera frames lost by the drivers within lost_frames_window_s: camera
  double logger_fill_max;       // logger buffer fuller than this (or dropping): logger
  double sensors_timeout_s;     // no nao/sensors frame for this long: no_sensors
  double status_timeout_s;      // a service silent this long is no longer reported
  // frame_rate_low when the service publishing topic i reports less than min_hz[i].
  std::vector<std::string> rate_topics;
  std::vector<double> rate_min_hz;
};
const runtime::ParamTable<Thresholds>& thresholds_table();

// Keys, limits, units and meaning: battery_table(); values: config/health.yaml (battery.*).
struct BatteryParams {
  bool charging_from_status;  // true: status word & mask; false: current above threshold
  uint32_t charging_status_mask;
  double charging_current_a;
};
const runtime::ParamTable<BatteryParams>& battery_table();

struct HealthConfig {
  std::string robot_name;        // not a parameter: the robot the node runs on
  std::string software_version;  // not a parameter: the build's git hash
  std::string config_hash;       // not a parameter: hash_config_dir() of the config folder
  Thresholds thresholds;
  BatteryParams battery;
  FallParams fall;
  LauncherParams launcher;
  bool insecure = false;  // the health node's participant runs without DDS Security
};
// The parameters of HealthConfig (thresholds.*, battery.*, fall.*, launcher.*), as
// config/health.yaml has them. Team and player number are not among them: they are the robot's
// identity (nao/identity, set_identity()).
const runtime::ParamTable<HealthConfig>& health_table();

// Names of the warning bits, in bit order (nao::WARN_*); kLastWarning is the highest bit.
const char* warning_name(uint32_t bit);
inline constexpr uint32_t kLastWarning = nao::WARN_FIELD_COLOR;

class HealthAggregator {
public:
  // Throws std::invalid_argument naming the key when cfg is outside health_table()'s limits.
  explicit HealthAggregator(HealthConfig cfg);

  // 83 Hz: copies a few floats, allocates nothing.
  void on_sensors(const nao::SensorFrame& s, uint64_t now_ns);
  void on_hal_status(const nao::HalStatus& s, uint64_t now_ns);
  void on_service_status(const nao::ServiceStatus& s, uint64_t now_ns);
  void on_logger_status(const nao::LoggerStatus& s, uint64_t now_ns);
  void on_camera_status(const nao::CameraStatus& s, uint64_t now_ns);
  void on_field_color(const nao::FieldColor& m, uint64_t now_ns);
  void on_launcher_status(const nao::LauncherStatus& s, uint64_t now_ns) { launcher_.update(s, now_ns); }
  void set_system(const SystemSample& s) { system_ = s; }
  // The robot's identity (nao/identity): the numbers team/health carries.
  void set_identity(const runtime::RobotIdentity& id) { identity_ = id; }

  // Fills out (every field) for the moment now_ns; called at 1 Hz.
  void make(nao::RobotHealth& out, uint64_t now_ns, double uptime_s);

  uint32_t falls() const { return falls_.falls(); }
  bool fallen() const { return falls_.fallen(); }

private:
  HealthConfig cfg_;
  FallDetector falls_;

  bool have_sensors_ = false;
  uint64_t sensors_ns_ = 0;
  float battery_charge_ = kNaN;
  float battery_current_a_ = kNaN;
  float battery_status_ = kNaN;
  float battery_temperature_c_ = kNaN;
  std::array<float, nao::JOINT_COUNT> joint_temperature_c_{};

  bool have_hal_ = false;
  uint64_t lost_frames_ = 0;
  uint64_t body_disconnects_ = 0;
  CounterWindow lost_window_;        // hal's lost frames, for the lost_frames window
  CounterWindow disconnect_window_;  // and its body disconnects

  bool have_camera_ = false;
  uint64_t camera_ns_ = 0;
  uint64_t camera_dropped_ = 0;  // all cameras
  uint8_t cameras_enabled_ = 0;
  uint8_t cameras_streaming_ = 0;
  CounterWindow camera_drop_window_;
  struct NotRendered {
    uint64_t count = 0, ns = 0;
    double hz = 0;       // the larger of the last two camera status periods
    double last_hz = 0;  // the last period's
  };
  NotRendered not_rendered_[2];

  struct FieldColorSeen {
    bool heard = false;
    uint64_t ns = 0;
    bool confident = false;
    float confidence = kNaN;
    float boundary_valid_share = kNaN;
  };
  std::array<FieldColorSeen, 2> field_color_{};

  bool have_logger_ = false;
  uint64_t logger_ns_ = 0;
  float logger_fill_ = kNaN;
  uint64_t logger_dropped_ = 0;
  uint64_t logger_dropped_before_ = 0;
  bool logger_error_ = false;

  struct ServiceEntry {
    uint64_t ns;
    nao::ServiceStatus status;
  };
  std::map<std::string, ServiceEntry> services_;

  SystemSample system_;
  runtime::RobotIdentity identity_;
  LauncherWatch launcher_;
};

}  // namespace naostack::health
