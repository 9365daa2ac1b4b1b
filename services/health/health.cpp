#include "services/health/health.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace naostack::health {

namespace {

// The library's own checks: what a table's limits and rules say, as std::invalid_argument.
template <class S> void require_valid(const runtime::ParamTable<S>& table, const S& s)
{
  if (const std::string what = table.check(s); !what.empty()) throw std::invalid_argument("health: " + what);
}

}  // namespace

// ---- parameters ------------------------------------------------------------------------------
// The paper gives no numbers for these (§5.2 names what to watch); the values in
// config/health.yaml are NAO V6 operating limits.

const runtime::ParamTable<FallParams>& fall_table()
{
  using runtime::above;
  using runtime::at_least;
  static const auto t =
      runtime::ParamTable<FallParams>()
          .number("fallen_angle_rad", &FallParams::fallen_angle_rad, above(0), "rad",
                  "torso tilt (X or Y) beyond which the robot is lying (§5.2: falls per robot)")
          .number("upright_angle_rad", &FallParams::upright_angle_rad, at_least(0), "rad",
                  "tilt below which it is up again (hysteresis: one count per fall)")
          .number("min_fallen_s", &FallParams::min_fallen_s, at_least(0), "s",
                  "tilt held this long, so a lean while kicking is not a fall")
          .rule("upright_angle_rad", [](const FallParams& p) {
            return p.upright_angle_rad < p.fallen_angle_rad ? "" : "must be below fall.fallen_angle_rad";
          });
  return t;
}

const runtime::ParamTable<LauncherParams>& launcher_table()
{
  using runtime::at_least;
  using runtime::in;
  static const auto t = runtime::ParamTable<LauncherParams>()
                            .number("restarts_max", &LauncherParams::restarts_max, at_least(0), "restarts",
                                    "more restarts (all processes) within the window: restarts")
                            .number("restarts_window_s", &LauncherParams::restarts_window_s, in(1, 3600), "s",
                                    "window of restarts_max; the launcher itself gives up after 5 restarts in 60 s")
                            // The launcher publishes at 1 Hz: below 1.5 s it would be lost between two statuses.
                            .number("timeout_s", &LauncherParams::timeout_s, in(1.5, 60), "s",
                                    "nao/launcher_status silent this long: launcher_lost, process states unknown");
  return t;
}

const runtime::ParamTable<SystemPaths>& system_table()
{
  static const auto t =
      runtime::ParamTable<SystemPaths>()
          .text("cpu_temperature_path", &SystemPaths::cpu_temperature, {},
                "CPU temperature file (thermal zone or hwmon temp*_input); \"\": none")
          .number("cpu_temperature_scale", &SystemPaths::cpu_temperature_scale, runtime::above(0), "degC per unit",
                  "factor from the file's number to degrees Celsius (sysfs: millidegrees, 0.001)")
          .text("loadavg_path", &SystemPaths::loadavg, {}, "load average file (/proc/loadavg)", true)
          .text("meminfo_path", &SystemPaths::meminfo, {}, "memory file (/proc/meminfo)", true);
  return t;
}

const runtime::ParamTable<Thresholds>& thresholds_table()
{
  using runtime::above;
  using runtime::any_number;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<Thresholds>()
          .number("battery_low", &Thresholds::battery_low, in(0, 1), "",
                  "charge below this (and not charging): battery_low, plan a replacement (§5.2)")
          .number("joint_hot_c", &Thresholds::joint_hot_c, any_number(), "degC",
                  "any joint at or above: joint_hot (§5.2 joint temperatures)")
          .number("cpu_hot_c", &Thresholds::cpu_hot_c, any_number(), "degC",
                  "CPU at or above: cpu_hot (§5.2 CPU temperature)")
          .number("lost_frames_max", &Thresholds::lost_frames_max, at_least(0), "frames",
                  "more lost LoLA frames within the window (or any body disconnect): lost_frames")
          .number("lost_frames_window_s", &Thresholds::lost_frames_window_s, above(0), "s",
                  "window of lost_frames_max, camera_dropped_max and logger drops")
          .number("camera_dropped_max", &Thresholds::camera_dropped_max, at_least(0), "frames",
                  "more camera frames lost by the drivers within the window: camera")
          .number("logger_fill_max", &Thresholds::logger_fill_max, in(0, 1), "",
                  "logger buffer (§4.1) fuller than this, or dropping: logger")
          .number("sensors_timeout_s", &Thresholds::sensors_timeout_s, above(0), "s",
                  "no nao/sensors frame for this long: no_sensors")
          .number("status_timeout_s", &Thresholds::status_timeout_s, above(0), "s",
                  "a node silent this long on nao/service_status (or nao/camera_status) is dropped")
          .texts("rate_topics", &Thresholds::rate_topics, 0, 64,
                 "frame_rate_low when the node publishing one of these reports less than its rate_min_hz (§5.2)")
          .numbers("rate_min_hz", &Thresholds::rate_min_hz, at_least(0), 0, 64, "Hz",
                   "minimum rate of each rate_topics entry")
          .rule("rate_min_hz", [](const Thresholds& t) {
            return t.rate_topics.size() == t.rate_min_hz.size()
                       ? ""
                       : "needs one minimum per entry of thresholds.rate_topics (" +
                             std::to_string(t.rate_topics.size()) + " vs " + std::to_string(t.rate_min_hz.size()) + ")";
          });
  return t;
}

const runtime::ParamTable<BatteryParams>& battery_table()
{
  static const auto t =
      runtime::ParamTable<BatteryParams>()
          .choice("charging_from", &BatteryParams::charging_from_status, {{"status", true}, {"current", false}},
                  "how charging is read: a bit of LoLA's battery status word, or the current above a threshold")
          .number("charging_status_mask", &BatteryParams::charging_status_mask, runtime::at_least(0), "",
                  "status word bits that mean charging (bit 7: 128), with charging_from status")
          .number("charging_current_a", &BatteryParams::charging_current_a, runtime::any_number(), "A",
                  "battery current above this is charging, with charging_from current");
  return t;
}

const runtime::ParamTable<HealthConfig>& health_table()
{
  static const auto t = runtime::ParamTable<HealthConfig>()
                            .nested("thresholds.", &HealthConfig::thresholds, thresholds_table())
                            .nested("battery.", &HealthConfig::battery, battery_table())
                            .nested("fall.", &HealthConfig::fall, fall_table())
                            .nested("launcher.", &HealthConfig::launcher, launcher_table());
  return t;
}

// ---- falls ---------------------------------------------------------------------------------

bool FallDetector::update(float angle_x_rad, float angle_y_rad, uint64_t stamp_ns)
{
  if (!std::isfinite(angle_x_rad) || !std::isfinite(angle_y_rad)) return false;
  const double tilt = std::max(std::fabs(angle_x_rad), std::fabs(angle_y_rad));
  if (fallen_) {
    if (tilt < p_.upright_angle_rad) {
      fallen_ = false;
      tilted_ = false;
    }
    return false;
  }
  if (tilt < p_.fallen_angle_rad) {
    tilted_ = false;
    return false;
  }
  if (!tilted_) {
    tilted_ = true;
    tilt_since_ns_ = stamp_ns;
  }
  if (stamp_ns >= tilt_since_ns_ && (stamp_ns - tilt_since_ns_) * 1e-9 >= p_.min_fallen_s) {
    fallen_ = true;
    ++falls_;
    return true;
  }
  return false;
}

// ---- the launcher's processes -----------------------------------------------------------------

LauncherWatch::LauncherWatch(const LauncherParams& p) : p_(p)
{
  require_valid(launcher_table(), p_);
  restarts_.reserve(kMaxRestartSamples);
  not_ready_.reserve(32);
}

void LauncherWatch::update(const nao::LauncherStatus& s, uint64_t now_ns)
{
  const bool first = !seen_;
  // The launcher numbers its statuses from 1: a number that went down is a launcher that started
  // again, whose counters all begin at 0, even where one has already grown past its old value.
  const bool new_launcher = !first && s.header().seq() < last_seq_;
  last_seq_ = s.header().seq();
  seen_ = true;
  seen_ns_ = now_ns;
  uint32_t total = 0, added = 0;
  failed_ = false;
  not_ready_.clear();
  std::map<std::string, uint32_t> counters;
  for (const auto& p : s.processes()) {
    const std::string name = p.name().to_string();
    const uint32_t n = p.restarts();
    total += n;
    if (!first) {
      const auto it = counters_.find(name);
      // A smaller counter (or a process health never saw): a launcher that started since we last
      // looked, counting from 0 — all it counts happened since. Never a negative count.
      const uint32_t before = new_launcher || it == counters_.end() || n < it->second ? 0 : it->second;
      added += n - before;
    }
    counters[name] = n;
    if (p.state() == nao::PROCESS_FAILED) failed_ = true;
    if (p.state() != nao::PROCESS_READY) not_ready_.push_back({name, p.state()});
  }
  counters_.swap(counters);
  total_ = total;
  if (added > 0) {
    if (restarts_.size() >= kMaxRestartSamples) {
      restarts_.back().count += added;  // bounded: the newest sample takes them (and ages out later)
      restarts_.back().ns = now_ns;
    } else {
      restarts_.push_back({now_ns, added});
    }
  }
}

uint32_t LauncherWatch::restarts_in_window(uint64_t now_ns)
{
  const uint64_t window_ns = static_cast<uint64_t>(p_.restarts_window_s * 1e9);
  size_t old = 0;
  while (old < restarts_.size() && now_ns >= restarts_[old].ns && now_ns - restarts_[old].ns > window_ns) ++old;
  restarts_.erase(restarts_.begin(), restarts_.begin() + static_cast<std::ptrdiff_t>(old));
  uint32_t n = 0;
  for (const auto& r : restarts_) n += r.count;
  return n;
}

uint32_t LauncherWatch::fill(nao::RobotHealth& h, uint64_t now_ns)
{
  uint32_t warn = 0;
  const double age_s = seen_ && now_ns >= seen_ns_ ? (now_ns - seen_ns_) * 1e-9 : 0.0;
  const bool fresh = seen_ && age_s <= p_.timeout_s;
  const uint32_t in_window = restarts_in_window(now_ns);
  h.launcher_age_s(seen_ ? static_cast<float>(age_s) : kNaN);
  h.restarts(total_);
  h.restarts_window(in_window);
  h.restarts_window_s(static_cast<float>(p_.restarts_window_s));
  h.not_ready().clear();
  h.not_ready_states().clear();
  // The restarts happened, whether or not the launcher still talks; the process states are only
  // known while it does.
  if (in_window > p_.restarts_max) warn |= nao::WARN_RESTARTS;
  if (fresh) {
    for (const auto& p : not_ready_) {
      if (h.not_ready().size() >= 32) break;
      h.not_ready().push_back(p.name);
      h.not_ready_states().push_back(p.state);
    }
    if (failed_) warn |= nao::WARN_PROCESS_FAILED;
  } else if (seen_) {
    warn |= nao::WARN_LAUNCHER_LOST;
  }
  return warn;
}

// ---- system --------------------------------------------------------------------------------

namespace {

bool read_file(const std::string& path, std::string& out)
{
  std::ifstream f(path);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return true;
}

void note(std::string& error, const std::string& what)
{
  if (!error.empty()) error += "; ";
  error += what;
}

}  // namespace

float parse_thermal(const std::string& text, double scale)
{
  const char* b = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(b, &end);
  if (end == b) return kNaN;
  while (*end == ' ' || *end == '\n' || *end == '\t' || *end == '\r') ++end;
  if (*end != '\0' || !std::isfinite(v)) return kNaN;
  return static_cast<float>(v * scale);
}

float parse_loadavg(const std::string& text)
{
  const char* b = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(b, &end);
  if (end == b || !std::isfinite(v) || v < 0) return kNaN;
  return static_cast<float>(v);
}

bool parse_meminfo(const std::string& text, float& used_mb, float& total_mb)
{
  // "MemTotal:  3891244 kB" ... "MemAvailable:  2431032 kB"; used = total - available.
  double total_kb = -1, avail_kb = -1;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    double* dst = nullptr;
    if (line.rfind("MemTotal:", 0) == 0) dst = &total_kb;
    if (line.rfind("MemAvailable:", 0) == 0) dst = &avail_kb;
    if (!dst) continue;
    const char* b = line.c_str() + line.find(':') + 1;
    char* end = nullptr;
    const double v = std::strtod(b, &end);
    if (end != b && std::isfinite(v) && v >= 0) *dst = v;
  }
  if (total_kb < 0 || avail_kb < 0 || avail_kb > total_kb) {
    used_mb = total_mb = kNaN;
    return false;
  }
  total_mb = static_cast<float>(total_kb / 1024.0);
  used_mb = static_cast<float>((total_kb - avail_kb) / 1024.0);
  return true;
}

SystemSample read_system(const SystemPaths& paths)
{
  SystemSample s;
  std::string text;
  if (paths.cpu_temperature.empty()) {
    note(s.error, "no CPU temperature path configured");
  } else if (!read_file(paths.cpu_temperature, text)) {
    note(s.error, "cannot read CPU temperature " + paths.cpu_temperature);
  } else if (s.cpu_temperature_c = parse_thermal(text, paths.cpu_temperature_scale); std::isnan(s.cpu_temperature_c)) {
    note(s.error, paths.cpu_temperature + ": not a temperature");
  }
  if (!read_file(paths.loadavg, text)) {
    note(s.error, "cannot read " + paths.loadavg);
  } else if (s.load_1min = parse_loadavg(text); std::isnan(s.load_1min)) {
    note(s.error, paths.loadavg + ": not a load average");
  }
  if (!read_file(paths.meminfo, text)) {
    note(s.error, "cannot read " + paths.meminfo);
  } else if (!parse_meminfo(text, s.memory_used_mb, s.memory_total_mb)) {
    note(s.error, paths.meminfo + ": no MemTotal/MemAvailable");
  }
  return s;
}

// ---- configuration hash ----------------------------------------------------------------------

std::string hash_config_dir(const std::string& dir)
{
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(fs::relative(it->path(), dir, ec).string());
  }
  std::sort(files.begin(), files.end());
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
    h ^= 0xff;  // separator, so "ab"+"c" and "a"+"bc" differ
    h *= 1099511628211ull;
  };
  std::string text;
  for (const auto& f : files) {
    mix(f);
    text.clear();
    read_file((fs::path(dir) / f).string(), text);
    mix(text);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// ---- the aggregator ------------------------------------------------------------------------

const char* warning_name(uint32_t bit)
{
  switch (bit) {
    case nao::WARN_BATTERY_LOW:
      return "battery_low";
    case nao::WARN_JOINT_HOT:
      return "joint_hot";
    case nao::WARN_FRAME_RATE_LOW:
      return "frame_rate_low";
    case nao::WARN_LOST_FRAMES:
      return "lost_frames";
    case nao::WARN_CPU_HOT:
      return "cpu_hot";
    case nao::WARN_LOGGER:
      return "logger";
    case nao::WARN_FALLEN:
      return "fallen";
    case nao::WARN_NO_SENSORS:
      return "no_sensors";
    case nao::WARN_RESTARTS:
      return "restarts";
    case nao::WARN_PROCESS_FAILED:
      return "process_failed";
    case nao::WARN_LAUNCHER_LOST:
      return "launcher_lost";
    case nao::WARN_CAMERA:
      return "camera";
    case nao::WARN_INSECURE:
      return "insecure";
    case nao::WARN_FIELD_COLOR:
      return "field_color";
    default:
      return "unknown";
  }
}

HealthAggregator::HealthAggregator(HealthConfig cfg) : cfg_(std::move(cfg)), falls_(cfg_.fall), launcher_(cfg_.launcher)
{
  require_valid(health_table(), cfg_);
  joint_temperature_c_.fill(kNaN);
}

void CounterWindow::add(uint64_t ns, uint64_t value)
{
  if (!samples_.empty() && value < samples_.back().value) samples_.clear();  // counting began again
  if (samples_.size() >= 120) samples_.erase(samples_.begin());
  samples_.push_back({ns, value});
}

uint64_t CounterWindow::growth(uint64_t now_ns, uint64_t window_ns) const
{
  if (samples_.empty()) return 0;
  const Sample* base = &samples_.front();
  for (const auto& s : samples_) {
    if (now_ns >= s.ns && now_ns - s.ns >= window_ns) base = &s;  // newest sample older than the window
  }
  return samples_.back().value - base->value;
}

void HealthAggregator::on_sensors(const nao::SensorFrame& s, uint64_t now_ns)
{
  have_sensors_ = true;
  sensors_ns_ = now_ns;
  battery_charge_ = s.battery_charge();
  battery_current_a_ = s.battery_current_a();
  battery_status_ = s.battery_status();
  battery_temperature_c_ = s.battery_temperature_c();
  std::copy(s.temperature_c().begin(), s.temperature_c().end(), joint_temperature_c_.begin());
  // The robot clock stamp of the frame (LoLA time); receipt time if the stamp is missing.
  falls_.update(s.angles_rad()[0], s.angles_rad()[1], s.header().stamp_ns() ? s.header().stamp_ns() : now_ns);
}

void HealthAggregator::on_hal_status(const nao::HalStatus& s, uint64_t now_ns)
{
  have_hal_ = true;
  lost_frames_ = s.lost_frames();
  body_disconnects_ = s.body_disconnects();
  lost_window_.add(now_ns, lost_frames_);
  disconnect_window_.add(now_ns, body_disconnects_);
}

void HealthAggregator::on_camera_status(const nao::CameraStatus& s, uint64_t now_ns)
{
  have_camera_ = true;
  camera_ns_ = now_ns;
  uint64_t dropped = 0;
  cameras_enabled_ = 0;
  cameras_streaming_ = 0;
  for (const auto& c : s.cameras()) {
    dropped += c.dropped();
    if (c.camera() <= 1) {
      // Periods the simulator could not render (0 from a real camera): the rate they cost is
      // the simulator's, not a low camera rate of the robot's (issue 20).
      NotRendered& n = not_rendered_[c.camera()];
      // The larger of the last two periods: the camera status and the publisher's rate are
      // counted over windows of their own, up to a period apart.
      if (n.ns && now_ns > n.ns && c.not_rendered() >= n.count) {
        const double hz = static_cast<double>(c.not_rendered() - n.count) / ((now_ns - n.ns) * 1e-9);
        n.hz = std::max(hz, n.last_hz);
        n.last_hz = hz;
      }
      n.count = c.not_rendered();
      n.ns = now_ns;
    }
    if (!c.enabled()) continue;
    ++cameras_enabled_;
    if (c.streaming()) ++cameras_streaming_;
  }
  camera_dropped_ = dropped;
  camera_drop_window_.add(now_ns, dropped);
}

void HealthAggregator::on_field_color(const nao::FieldColor& m, uint64_t now_ns)
{
  if (m.camera() > 1) return;
  FieldColorSeen& f = field_color_[m.camera()];
  f.heard = true;
  f.ns = now_ns;
  f.confident = m.confident();
  f.confidence = m.confidence();
  f.boundary_valid_share = m.boundary_valid_share();
}

void HealthAggregator::on_service_status(const nao::ServiceStatus& s, uint64_t now_ns)
{
  const std::string key = s.service().to_string();
  auto& e = services_[key];
  e.ns = now_ns;
  e.status = s;
}

void HealthAggregator::on_logger_status(const nao::LoggerStatus& s, uint64_t now_ns)
{
  if (have_logger_ && s.dropped_records() > logger_dropped_) logger_dropped_before_ = now_ns;  // dropping now
  have_logger_ = true;
  logger_ns_ = now_ns;
  logger_dropped_ = s.dropped_records();
  logger_fill_ =
      s.buffer_bytes() ? static_cast<float>(static_cast<double>(s.buffer_used_bytes()) / s.buffer_bytes()) : kNaN;
  logger_error_ = s.error().size() > 0;
}

void HealthAggregator::make(nao::RobotHealth& h, uint64_t now_ns, double uptime_s)
{
  const auto& th = cfg_.thresholds;
  auto age_s = [now_ns](uint64_t t) { return now_ns >= t ? (now_ns - t) * 1e-9 : 0.0; };
  uint32_t warn = 0;

  h.robot_name(cfg_.robot_name);
  h.player_number(static_cast<uint8_t>(identity_.player_number));
  h.team_number(static_cast<uint8_t>(identity_.team_number));
  h.goalkeeper(identity_.goalkeeper);
  h.identity_revision(identity_.revision);
  h.software_version(cfg_.software_version);
  h.config_hash(cfg_.config_hash);
  h.uptime_s(static_cast<float>(uptime_s));

  // Battery and joints: the newest sensor frame; NaN until one arrived or once it is stale.
  const bool sensors_fresh = have_sensors_ && age_s(sensors_ns_) <= th.sensors_timeout_s;
  if (!sensors_fresh) warn |= nao::WARN_NO_SENSORS;
  h.battery_charge(have_sensors_ ? battery_charge_ : kNaN);
  h.battery_current_a(have_sensors_ ? battery_current_a_ : kNaN);
  h.battery_temperature_c(have_sensors_ ? battery_temperature_c_ : kNaN);
  bool charging = false;
  if (have_sensors_) {
    if (cfg_.battery.charging_from_status) {
      charging = std::isfinite(battery_status_) && battery_status_ >= 0 && battery_status_ < 4294967296.0f &&
                 (static_cast<uint32_t>(battery_status_) & cfg_.battery.charging_status_mask) != 0;
    } else {
      charging = std::isfinite(battery_current_a_) && battery_current_a_ > cfg_.battery.charging_current_a;
    }
  }
  h.battery_charging(charging);
  if (have_sensors_ && std::isfinite(battery_charge_) && battery_charge_ < th.battery_low && !charging) {
    warn |= nao::WARN_BATTERY_LOW;
  }
  int hottest = -1;
  for (size_t j = 0; j < nao::JOINT_COUNT; ++j) {
    const float t = have_sensors_ ? joint_temperature_c_[j] : kNaN;
    h.joint_temperature_c()[j] = t;
    if (std::isfinite(t) && (hottest < 0 || t > joint_temperature_c_[hottest])) hottest = static_cast<int>(j);
  }
  h.hottest_joint(hottest < 0 ? 255 : static_cast<uint8_t>(hottest));
  if (hottest >= 0 && joint_temperature_c_[hottest] >= th.joint_hot_c) warn |= nao::WARN_JOINT_HOT;

  // System.
  h.cpu_temperature_c(system_.cpu_temperature_c);
  h.load_1min(system_.load_1min);
  h.memory_used_mb(system_.memory_used_mb);
  h.memory_total_mb(system_.memory_total_mb);
  if (std::isfinite(system_.cpu_temperature_c) && system_.cpu_temperature_c >= th.cpu_hot_c) warn |= nao::WARN_CPU_HOT;

  // Services: every fresh node's counters, as "service:topic"; stale nodes are dropped.
  for (auto it = services_.begin(); it != services_.end();) {
    if (age_s(it->second.ns) > th.status_timeout_s) {
      it = services_.erase(it);
    } else {
      ++it;
    }
  }
  h.topics().clear();
  for (const auto& [name, e] : services_) {
    for (const auto& t : e.status.topics()) {
      if (h.topics().size() >= 64) break;
      nao::TopicStats ts = t;
      ts.topic(name + ":" + t.topic().to_string());
      h.topics().push_back(ts);
    }
  }
  for (size_t i = 0; i < th.rate_topics.size(); ++i) {
    for (const auto& [name, e] : services_) {
      for (const auto& t : e.status.topics()) {
        const std::string topic = t.topic().to_string();
        const int cam = topic == "nao/camera/upper" ? 0 : topic == "nao/camera/lower" ? 1 : -1;
        const double lag_hz =
            cam >= 0 && have_camera_ && age_s(camera_ns_) <= th.status_timeout_s ? not_rendered_[cam].hz : 0.0;
        if (t.output() && topic == th.rate_topics[i] &&
            !(t.rate_hz() + lag_hz >= th.rate_min_hz[i])) {  // NaN counts as low
          warn |= nao::WARN_FRAME_RATE_LOW;
        }
      }
    }
  }

  // LoLA frame losses within the window (§5.2: spot a problem before the robot underperforms).
  h.lost_frames(lost_frames_);
  h.body_disconnects(body_disconnects_);
  const uint64_t window_ns = static_cast<uint64_t>(th.lost_frames_window_s * 1e9);
  if (have_hal_ && (lost_window_.growth(now_ns, window_ns) > th.lost_frames_max ||
                    disconnect_window_.growth(now_ns, window_ns) > 0)) {
    warn |= nao::WARN_LOST_FRAMES;
  }

  // Cameras: one enabled and not streaming, drivers losing frames, or the camera node gone silent.
  h.camera_dropped(camera_dropped_);
  const bool camera_fresh = have_camera_ && age_s(camera_ns_) <= th.status_timeout_s;
  h.cameras_enabled(camera_fresh ? cameras_enabled_ : 0);
  h.cameras_streaming(camera_fresh ? cameras_streaming_ : 0);
  if (have_camera_ && (!camera_fresh || cameras_streaming_ < cameras_enabled_ ||
                       camera_drop_window_.growth(now_ns, window_ns) > th.camera_dropped_max)) {
    warn |= nao::WARN_CAMERA;
  }

  // Field colour (issue 17, paper §5: a wrong colour calibration makes robots blind): every camera
  // whose model reported must be confident and still reporting.
  for (size_t c = 0; c < 2; ++c) {
    const FieldColorSeen& f = field_color_[c];
    const bool fresh = f.heard && age_s(f.ns) <= th.status_timeout_s;
    h.field_color_confidence()[c] = fresh ? f.confidence : kNaN;
    h.boundary_valid_share()[c] = fresh ? f.boundary_valid_share : kNaN;
    if (f.heard && (!fresh || !f.confident)) warn |= nao::WARN_FIELD_COLOR;
  }

  // Logger.
  h.logger_fill(have_logger_ ? logger_fill_ : kNaN);
  h.logger_dropped(logger_dropped_);
  if (have_logger_ && age_s(logger_ns_) <= th.status_timeout_s) {
    if (logger_error_ || (std::isfinite(logger_fill_) && logger_fill_ > th.logger_fill_max) ||
        (logger_dropped_before_ && age_s(logger_dropped_before_) <= th.lost_frames_window_s)) {
      warn |= nao::WARN_LOGGER;
    }
  }

  h.falls(falls_.falls());
  if (falls_.fallen()) warn |= nao::WARN_FALLEN;

  // Launcher: restarts and processes not ready (nothing, and no warning, without a launcher).
  warn |= launcher_.fill(h, now_ns);

  h.insecure(cfg_.insecure);
  if (cfg_.insecure) warn |= nao::WARN_INSECURE;

  h.warnings(warn);
  h.warning_names().clear();
  for (uint32_t bit = 1; bit != 0 && bit <= kLastWarning; bit <<= 1) {
    if (warn & bit) h.warning_names().push_back(warning_name(bit));
  }
}

}  // namespace naostack::health
