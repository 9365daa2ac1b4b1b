#include "monitor/monitor_state.hpp"

#include "services/health/health.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace naostack::monitor {

namespace {

// LoLA joint order (DESIGN.md §6).
const char* const kJointNames[nao::JOINT_COUNT] = {"HeadYaw",     "HeadPitch",  "LShoulderPitch", "LShoulderRoll",
                                                   "LElbowYaw",   "LElbowRoll", "LWristYaw",      "LHipYawPitch",
                                                   "LHipRoll",    "LHipPitch",  "LKneePitch",     "LAnklePitch",
                                                   "LAnkleRoll",  "RHipRoll",   "RHipPitch",      "RKneePitch",
                                                   "RAnklePitch", "RAnkleRoll", "RShoulderPitch", "RShoulderRoll",
                                                   "RElbowYaw",   "RElbowRoll", "RWristYaw",      "LHand",
                                                   "RHand"};

const char* const kGameStates[] = {"initial", "ready", "set", "playing", "finished"};

double age_s(uint64_t now, uint64_t t)
{
  return t && now >= t ? (now - t) * 1e-9 : -1.0;
}

std::string wall_clock()
{
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void key(std::string& out, const char* k)
{
  if (!out.empty() && out.back() != '{' && out.back() != '[') out += ',';
  out += '"';
  out += k;
  out += "\":";
}

void num(std::string& out, const char* k, double v)
{
  key(out, k);
  json_number(out, v);
}

void str(std::string& out, const char* k, const std::string& v)
{
  key(out, k);
  json_string(out, v);
}

void boolean(std::string& out, const char* k, bool v)
{
  key(out, k);
  out += v ? "true" : "false";
}

void comma(std::string& out)
{
  if (!out.empty() && out.back() != '[' && out.back() != '{') out += ',';
}

}  // namespace

MonitorState::MonitorState(MonitorConfig cfg) : cfg_(std::move(cfg))
{
  if (!cfg_.protocol_path.empty()) {
    const bool fresh = !std::ifstream(cfg_.protocol_path).good();
    protocol_.open(cfg_.protocol_path, std::ios::app);
    if (!protocol_) throw std::runtime_error("monitor: cannot open the match protocol " + cfg_.protocol_path);
    if (fresh) protocol_ << "time_utc,game_state,secs_remaining,robot,team,player,event,detail\n" << std::flush;
  }
}

void MonitorState::changed()
{
  ++version_;
  cv_.notify_all();
}

void MonitorState::event(uint64_t, const Robot& r, const std::string& what, const std::string& detail)
{
  if (!protocol_.is_open()) return;
  std::string gs, secs;
  if (have_game_) {
    gs = game_.state() < 5 ? kGameStates[game_.state()] : std::to_string(game_.state());
    secs = std::to_string(game_.secs_remaining());
  }
  protocol_ << wall_clock() << ',' << gs << ',' << secs << ',' << csv_field(r.name) << ','
            << int(r.health.team_number()) << ',' << int(r.health.player_number()) << ',' << what << ','
            << csv_field(detail) << '\n'
            << std::flush;  // every line on disk at once: the laptop may lose power at the field
}

void MonitorState::evict(const std::string& keep)
{
  while (robots_.size() > cfg_.max_robots) {
    auto victim = robots_.end();
    for (auto it = robots_.begin(); it != robots_.end(); ++it) {
      if (it->second.online || it->first == selected_ || it->first == keep) continue;
      if (victim == robots_.end() || it->second.last_seen_ns < victim->second.last_seen_ns) victim = it;
    }
    if (victim == robots_.end()) {  // all online: the one heard from longest ago
      for (auto it = robots_.begin(); it != robots_.end(); ++it) {
        if (it->first == selected_ || it->first == keep) continue;
        if (victim == robots_.end() || it->second.last_seen_ns < victim->second.last_seen_ns) victim = it;
      }
    }
    if (victim == robots_.end()) return;
    robots_.erase(victim);
  }
}

MonitorState::Robot* MonitorState::robot_for(const std::string& name, uint64_t now_ns)
{
  auto it = robots_.find(name);
  if (it != robots_.end()) return &it->second;
  Robot r;
  r.name = name;
  r.first_seen_ns = now_ns;
  robots_[name] = std::move(r);
  evict(name);
  it = robots_.find(name);
  return it == robots_.end() ? nullptr : &it->second;
}

void MonitorState::on_health(const nao::RobotHealth& h, const std::string& writer, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  std::string name = sanitize(h.robot_name().to_string(), 32);
  if (name.empty()) name = "(unnamed " + writer.substr(0, 8) + ")";
  Robot* r = robot_for(name, now_ns);
  if (!r) return;
  const bool was_online = r->online;
  r->writer = writer;
  r->online = true;
  r->last_seen_ns = now_ns;
  r->health = h;
  r->warning_names.clear();
  for (const auto& w : h.warning_names()) r->warning_names.push_back(sanitize(w.to_string(), 32));
  r->not_ready.clear();
  for (size_t i = 0; i < h.not_ready().size(); ++i) {
    // A robot sending fewer states than names (garbage): "?" rather than a guess.
    r->not_ready.emplace_back(sanitize(h.not_ready()[i].to_string(), 32),
                              i < h.not_ready_states().size() ? process_state_name(h.not_ready_states()[i]) : "?");
  }
  r->software_version = sanitize(h.software_version().to_string(), 48);
  r->config_hash = sanitize(h.config_hash().to_string(), 24);

  // Falls: the robot counts them since its start; the protocol counts what happened while we
  // watched (a smaller counter means the robot restarted).
  if (r->falls_known && h.falls() > r->falls_raw) {
    const uint32_t n = h.falls() - r->falls_raw;
    r->falls += n;
    event(now_ns, *r, "fall", std::to_string(r->falls) + " this session");
  }
  r->falls_raw = h.falls();
  r->falls_known = true;

  if (!was_online) {
    // A robot appearing with the player number of another robot that went offline replaces it.
    if (h.player_number() != 0) {
      for (auto& [other_name, o] : robots_) {
        if (&o == r || o.online || o.health.player_number() != h.player_number() ||
            o.health.team_number() != h.team_number() || o.last_seen_ns == 0) {
          continue;
        }
        r->replacements++;
        event(now_ns, *r, "replacement", "replaces " + other_name + " as player " + std::to_string(h.player_number()));
        o.health.player_number(0);  // the replaced robot no longer holds the number
        break;
      }
    }
    event(now_ns, *r, "online", r->software_version);
  }
  if (selected_.empty()) selected_ = name;
  changed();
}

void MonitorState::on_overheard(const std::string& raw_name, const Overheard& m, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  const std::string name = sanitize(raw_name, 32);
  Robot* r = robot_for(name, now_ns);
  if (!r) return;
  const bool was_online = r->online;
  r->online = true;
  r->overheard = true;
  r->heard = m;
  r->last_seen_ns = now_ns;
  nao::RobotHealth& h = r->health;
  h.robot_name(name);
  h.team_number(static_cast<uint8_t>(m.team));
  h.player_number(static_cast<uint8_t>(m.player));
  h.goalkeeper(m.goalkeeper);
  h.battery_charge(m.battery);
  h.hottest_joint(255);  // which joint is not in the message; hottest_c comes from `heard`
  h.warnings(m.trouble | (m.fallen ? nao::WARN_FALLEN : 0u));
  r->warning_names.clear();
  for (uint32_t bit = 1; bit != 0 && bit <= 0x8000u; bit <<= 1) {
    const char* w = health::warning_name(bit);
    if ((h.warnings() & bit) && w && *w) r->warning_names.push_back(w);
  }
  char id[16];
  std::snprintf(id, sizeof id, "%08x", m.build_id);
  r->software_version = std::string("build ") + id;
  if (!was_online) event(now_ns, *r, "online", "team messages from " + m.from);
  if (selected_.empty()) selected_ = name;
  changed();
}

void MonitorState::set_offline(Robot& r, uint64_t now_ns, const char* why)
{
  if (!r.online) return;
  r.online = false;
  r.offline_events++;
  event(now_ns, r, "offline", why);
  changed();
}

void MonitorState::on_writer_lost(const std::string& writer, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  for (auto& [name, r] : robots_) {
    if (r.writer == writer) set_offline(r, now_ns, "liveliness lost");
  }
}

void MonitorState::tick(uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  for (auto& [name, r] : robots_) {
    const double limit = r.overheard ? cfg_.overheard_offline_after_s : cfg_.offline_after_s;
    if (r.online && age_s(now_ns, r.last_seen_ns) > limit)
      set_offline(r, now_ns, r.overheard ? "no team messages" : "no health samples");
  }
}

void MonitorState::on_game_state(const nao::GameState& g, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  have_game_ = true;
  game_ns_ = now_ns;
  game_ = g;
  // Penalties per robot: a player's penalty going from none to some is one penalty (§5.2 protocol).
  for (auto& [name, r] : robots_) {
    const uint8_t p = r.health.player_number();
    if (p == 0 || p > 20) continue;
    for (const auto& t : g.teams()) {
      if (t.team_number() != r.health.team_number()) continue;
      const uint8_t pen = t.players()[p - 1].penalty();
      if (pen != 0 && r.last_penalty == 0) {
        r.penalties++;
        event(now_ns, r, "penalty", "penalty " + std::to_string(pen));
      }
      r.last_penalty = pen;
    }
  }
  changed();
}

void MonitorState::on_thumbnail(const nao::Thumbnail& t, uint64_t now_ns)
{
  const int cam = t.camera() ? 1 : 0;
  const size_t n = static_cast<size_t>(t.width()) * t.height();
  if (n == 0 || n != t.pixels().size()) return;  // inconsistent size: not drawn
  std::lock_guard lock(mu_);
  live_.thumbnail_ns[cam] = now_ns;
  live_.thumb_w[cam] = t.width();
  live_.thumb_h[cam] = t.height();
  auto& rgb = live_.thumb_rgb[cam];
  rgb.resize(n * 3);
  for (size_t i = 0; i < n; ++i) thumbnail_rgb(t.pixels()[i], &rgb[i * 3]);
  changed();
}

void MonitorState::on_field_boundary(const nao::FieldBoundary& b, uint64_t now_ns)
{
  const int cam = b.camera() ? 1 : 0;
  std::lock_guard lock(mu_);
  live_.boundary_ns[cam] = now_ns;
  live_.boundary[cam].assign(b.hull_image().begin(), b.hull_image().end());
  if (!b.valid()) live_.boundary[cam].clear();
  changed();
}

void MonitorState::on_visual_obstacles(const nao::VisualObstacles& v, uint64_t now_ns)
{
  const int cam = v.camera() ? 1 : 0;
  std::lock_guard lock(mu_);
  live_.visual_ns[cam] = now_ns;
  live_.visual[cam].assign(v.obstacles().begin(), v.obstacles().end());
  changed();
}

void MonitorState::on_us_obstacles(const nao::UsObstacles& u, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  live_.us_ns = now_ns;
  live_.us = u;
  changed();
}

void MonitorState::on_obstacle_model(const nao::ObstacleModel& m, uint64_t now_ns)
{
  std::lock_guard lock(mu_);
  live_.model_ns = now_ns;
  live_.model = m;
  changed();
}

bool MonitorState::select(const std::string& robot)
{
  std::lock_guard lock(mu_);
  if (!robots_.count(robot)) return false;
  if (robot != selected_) {
    selected_ = robot;
    live_ = Live{};
  }
  changed();
  return true;
}

std::string MonitorState::selected() const
{
  std::lock_guard lock(mu_);
  return selected_;
}

uint64_t MonitorState::version() const
{
  std::lock_guard lock(mu_);
  return version_;
}

uint64_t MonitorState::wait_change(uint64_t seen, int timeout_ms) const
{
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return version_ > seen; });
  return version_;
}

size_t MonitorState::robot_count() const
{
  std::lock_guard lock(mu_);
  return robots_.size();
}

bool MonitorState::online(const std::string& robot) const
{
  std::lock_guard lock(mu_);
  auto it = robots_.find(robot);
  return it != robots_.end() && it->second.online;
}

std::string MonitorState::json(uint64_t now_ns) const
{
  std::lock_guard lock(mu_);
  std::string o;
  o.reserve(16384);
  o += '{';
  num(o, "version", static_cast<double>(version_));
  str(o, "selected", selected_);
  key(o, "robots");
  o += '[';
  for (const auto& [name, r] : robots_) {
    const auto& h = r.health;
    comma(o);
    o += '{';
    str(o, "name", name);
    boolean(o, "online", r.online);
    num(o, "age_s", age_s(now_ns, r.last_seen_ns));
    num(o, "player", h.player_number());
    num(o, "team", h.team_number());
    num(o, "battery", h.battery_charge());
    num(o, "battery_current_a", h.battery_current_a());
    boolean(o, "charging", h.battery_charging());
    num(o, "battery_temperature_c", h.battery_temperature_c());
    const uint8_t hj = h.hottest_joint();
    str(o, "hottest_joint", hj < nao::JOINT_COUNT ? kJointNames[hj] : "");
    num(o, "hottest_c", r.overheard ? r.heard.hottest_c : hj < nao::JOINT_COUNT ? h.joint_temperature_c()[hj] : NAN);
    // Game mode: this row is known only from the robot's team messages (no DDS): what they do not
    // carry is null.
    boolean(o, "overheard", r.overheard);
    if (r.overheard) {
      str(o, "source", "team messages from " + r.heard.from);
      num(o, "messages", static_cast<double>(r.heard.received));
      num(o, "messages_lost", static_cast<double>(r.heard.lost));
    }
    num(o, "cpu_c", h.cpu_temperature_c());
    num(o, "load", h.load_1min());
    num(o, "mem_used_mb", h.memory_used_mb());
    num(o, "mem_total_mb", h.memory_total_mb());
    num(o, "lost_frames", static_cast<double>(h.lost_frames()));
    num(o, "body_disconnects", static_cast<double>(h.body_disconnects()));
    num(o, "camera_dropped", static_cast<double>(h.camera_dropped()));
    num(o, "cameras_enabled", h.cameras_enabled());
    num(o, "cameras_streaming", h.cameras_streaming());
    num(o, "logger_fill", h.logger_fill());
    num(o, "logger_dropped", static_cast<double>(h.logger_dropped()));
    num(o, "falls_total", h.falls());
    num(o, "falls", r.falls);
    num(o, "penalties", r.penalties);
    num(o, "replacements", r.replacements);
    num(o, "uptime_s", h.uptime_s());
    boolean(o, "insecure", h.insecure());  // no DDS Security on the robot: not for a game
    // Field-colour model confidence and valid-boundary share per camera (upper, lower), null unknown.
    num(o, "field_color_upper", h.field_color_confidence()[0]);
    num(o, "field_color_lower", h.field_color_confidence()[1]);
    num(o, "boundary_valid_upper", h.boundary_valid_share()[0]);
    num(o, "boundary_valid_lower", h.boundary_valid_share()[1]);
    num(o, "warnings", h.warnings());
    key(o, "warning_names");
    o += '[';
    for (const auto& w : r.warning_names) {
      comma(o);
      json_string(o, w);
    }
    o += ']';
    // The launcher's view (health folds nao/launcher_status): launcher_age_s null = no launcher.
    num(o, "launcher_age_s", h.launcher_age_s());
    num(o, "restarts", h.restarts());
    num(o, "restarts_window", h.restarts_window());
    num(o, "restarts_window_s", h.restarts_window_s());
    key(o, "not_ready");
    o += '[';
    for (const auto& [proc, state] : r.not_ready) {
      comma(o);
      o += '{';
      str(o, "name", proc);
      str(o, "state", state);
      o += '}';
    }
    o += ']';
    str(o, "version", r.software_version);
    str(o, "config_hash", r.config_hash);
    o += '}';
  }
  o += ']';

  key(o, "game");
  if (!have_game_) {
    o += "null";
  } else {
    o += '{';
    str(o, "state", game_.state() < 5 ? kGameStates[game_.state()] : std::to_string(game_.state()));
    num(o, "secs_remaining", game_.secs_remaining());
    num(o, "first_half", game_.first_half());
    num(o, "age_s", age_s(now_ns, game_ns_));
    key(o, "teams");
    o += '[';
    for (const auto& t : game_.teams()) {
      comma(o);
      o += '{';
      num(o, "team", t.team_number());
      num(o, "score", t.score());
      key(o, "penalized");
      o += '[';
      const size_t n = std::min<size_t>(game_.players_per_team() ? game_.players_per_team() : 20, 20);
      for (size_t i = 0; i < n; ++i) {
        comma(o);
        json_number(o, t.players()[i].penalty());
      }
      o += "]}";
    }
    o += "]}";
  }

  key(o, "live");
  o += '{';
  str(o, "robot", selected_);
  if (auto it = robots_.find(selected_); it != robots_.end()) {
    key(o, "topics");
    o += '[';
    for (const auto& t : it->second.health.topics()) {
      comma(o);
      o += '{';
      str(o, "topic", sanitize(t.topic().to_string(), 64));
      boolean(o, "output", t.output());
      num(o, "rate_hz", t.rate_hz());
      num(o, "mean_us", t.handler_mean_us());
      num(o, "max_us", t.handler_max_us());
      o += '}';
    }
    o += ']';
  }
  key(o, "cameras");
  o += '[';
  for (int cam = 0; cam < 2; ++cam) {
    comma(o);
    o += '{';
    num(o, "camera", cam);
    num(o, "thumb_age_s", age_s(now_ns, live_.thumbnail_ns[cam]));
    num(o, "thumb_w", live_.thumb_w[cam]);
    num(o, "thumb_h", live_.thumb_h[cam]);
    str(o, "thumb_rgb", base64(live_.thumb_rgb[cam].data(), live_.thumb_rgb[cam].size()));
    num(o, "boundary_age_s", age_s(now_ns, live_.boundary_ns[cam]));
    key(o, "boundary");
    o += '[';
    for (const auto& p : live_.boundary[cam]) {
      comma(o);
      o += '[';
      json_number(o, p.x());
      o += ',';
      json_number(o, p.y());
      o += ']';
    }
    o += ']';
    num(o, "obstacles_age_s", age_s(now_ns, live_.visual_ns[cam]));
    key(o, "obstacles");
    o += '[';
    for (const auto& v : live_.visual[cam]) {
      comma(o);
      o += '{';
      num(o, "u", v.foot_image().x());
      num(o, "v", v.foot_image().y());
      num(o, "x", v.foot_field_m().x());
      num(o, "y", v.foot_field_m().y());
      num(o, "width_m", v.width_m());
      num(o, "height_m", v.height_m());
      boolean(o, "stitched", v.stitched());
      o += '}';
    }
    o += "]}";
  }
  o += ']';
  num(o, "us_age_s", age_s(now_ns, live_.us_ns));
  key(o, "us");
  o += '[';
  for (const auto& u : live_.us.obstacles()) {
    comma(o);
    o += '{';
    num(o, "x", u.center_m().x());
    num(o, "y", u.center_m().y());
    num(o, "xx", u.covariance().xx());
    num(o, "xy", u.covariance().xy());
    num(o, "yy", u.covariance().yy());
    num(o, "cells", u.cells());
    o += '}';
  }
  o += ']';
  const size_t cells = live_.us.grid_cells();
  if (cells > 0 && cells * cells == live_.us.grid().size()) {
    key(o, "grid");
    o += '{';
    num(o, "cells", static_cast<double>(cells));
    num(o, "cell_m", live_.us.cell_size_m());
    str(o, "b64", base64(live_.us.grid().data(), live_.us.grid().size()));
    o += '}';
  }
  num(o, "model_age_s", age_s(now_ns, live_.model_ns));
  key(o, "model");
  o += '[';
  for (const auto& t : live_.model.obstacles()) {
    comma(o);
    o += '{';
    num(o, "id", t.id());
    num(o, "x", t.position_m().x());
    num(o, "y", t.position_m().y());
    num(o, "xx", t.covariance().xx());
    num(o, "yy", t.covariance().yy());
    num(o, "sources", t.sources());
    o += '}';
  }
  o += "]}}";
  return o;
}

std::string MonitorState::text(uint64_t now_ns) const
{
  std::lock_guard lock(mu_);
  auto f = [](double v, const char* fmt) {
    if (!std::isfinite(v)) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof b, fmt, v);
    return std::string(b);
  };
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-7s %3s %5s %6s %8s %6s %5s %6s %7s %7s %9s %5s %s\n", "robot", "state",
                "pl", "batt", "cpu", "hot_c", "load", "falls", "lost", "cameras", "field", "restarts", "age",
                "warnings");
  out += line;
  for (const auto& [name, r] : robots_) {
    const auto& h = r.health;
    std::string warn;
    for (const auto& w : r.warning_names) warn += (warn.empty() ? "" : ",") + w;
    const uint8_t hj = h.hottest_joint();
    // Restarts: total/within the window; "-" without a launcher.
    const std::string restarts = !std::isfinite(h.launcher_age_s()) || h.launcher_age_s() < 0
                                     ? "-"
                                     : std::to_string(h.restarts()) + "/" + std::to_string(h.restarts_window());
    // Cameras: streaming/enabled, "-" without a camera node.
    const std::string cameras = h.cameras_enabled() == 0
                                    ? "-"
                                    : std::to_string(h.cameras_streaming()) + "/" + std::to_string(h.cameras_enabled());
    // Field colour: the model's confidence in % per camera, upper/lower, "-" where none reports.
    const std::string field =
        f(h.field_color_confidence()[0] * 100.0, "%.0f") + "/" + f(h.field_color_confidence()[1] * 100.0, "%.0f");
    std::snprintf(line, sizeof line, "%-20s %-7s %3d %5s %6s %8s %6s %5u %6llu %7s %7s %9s %5s %s", name.c_str(),
                  r.online ? "online" : "OFFLINE", int(h.player_number()),
                  f(h.battery_charge() * 100.0, "%.0f%%").c_str(), f(h.cpu_temperature_c(), "%.1f").c_str(),
                  f(hj < nao::JOINT_COUNT ? h.joint_temperature_c()[hj] : NAN, "%.1f").c_str(),
                  f(h.load_1min(), "%.2f").c_str(), r.falls, static_cast<unsigned long long>(h.lost_frames()),
                  cameras.c_str(), field.c_str(), restarts.c_str(), f(age_s(now_ns, r.last_seen_ns), "%.1f").c_str(),
                  warn.c_str());
    out += line;
    if (!r.not_ready.empty()) {
      out += " not ready:";
      for (const auto& [proc, state] : r.not_ready) out += " " + proc + "(" + state + ")";
    }
    out += '\n';
  }
  if (have_game_) {
    std::snprintf(line, sizeof line, "game: %s, %d s remaining, score %d:%d\n",
                  game_.state() < 5 ? kGameStates[game_.state()] : "?", int(game_.secs_remaining()),
                  int(game_.teams()[0].score()), int(game_.teams()[1].score()));
    out += line;
  }
  return out;
}

std::string MonitorState::protocol_csv() const
{
  std::lock_guard lock(mu_);
  std::string out = "robot,team,player,falls,penalties,replacements,offline_events,online,software_version\n";
  for (const auto& [name, r] : robots_) {
    out += csv_field(name) + ',' + std::to_string(r.health.team_number()) + ',' +
           std::to_string(r.health.player_number()) + ',' + std::to_string(r.falls) + ',' +
           std::to_string(r.penalties) + ',' + std::to_string(r.replacements) + ',' + std::to_string(r.offline_events) +
           ',' + (r.online ? "1" : "0") + ',' + csv_field(r.software_version) + '\n';
  }
  return out;
}

}  // namespace naostack::monitor
