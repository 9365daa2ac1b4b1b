// What the laptop monitor knows (paper §5.1-5.2: robots stay connected to "a computer that runs a
// monitoring tool"; "a protocol is hand-written ... which robot has fallen how many times"): the
// robot table from team/health, the live view of one chosen robot, the game state, and the match
// protocol. Plain C++ and thread-safe; no DDS (monitor/main.cpp feeds it) and no HTTP.
#pragma once

#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "monitor/format.hpp"
#include "nao.h"

namespace naostack::monitor {

struct MonitorConfig {
  double offline_after_s = 2.5;  // no health sample for this long: offline, even without liveliness news
  size_t max_robots = 64;        // rows kept; the oldest offline robot goes first
  std::string protocol_path;     // CSV event log; empty: none
  // A robot known only from its team messages (game mode) is offline after this long: robots
  // with nothing new send a heartbeat every 15 s (config/team_comm.yaml).
  double overheard_offline_after_s = 35.0;
};

// What the monitor in game mode overhears of one robot: its last team message (issue 18).
struct Overheard {
  int team = 0;
  int player = 0;
  bool goalkeeper = false;
  bool fallen = false;
  float battery = NAN;  // 0..1
  float hottest_c = NAN;
  uint32_t trouble = 0;  // the WARN_* bits the robot's health had (low 16)
  uint32_t build_id = 0;
  uint64_t received = 0;
  uint64_t lost = 0;
  std::string from;  // sender address
};

class MonitorState {
public:
  explicit MonitorState(MonitorConfig cfg);

  // team/health sample from the writer `writer` (a DDS publication handle as text).
  void on_health(const nao::RobotHealth& h, const std::string& writer, uint64_t now_ns);
  // Liveliness lost or writer gone (DDS): every robot of that writer goes offline now.
  void on_writer_lost(const std::string& writer, uint64_t now_ns);
  void on_game_state(const nao::GameState& g, uint64_t now_ns);
  // Perception of the selected robot.
  void on_thumbnail(const nao::Thumbnail& t, uint64_t now_ns);
  void on_field_boundary(const nao::FieldBoundary& b, uint64_t now_ns);
  void on_visual_obstacles(const nao::VisualObstacles& v, uint64_t now_ns);
  void on_us_obstacles(const nao::UsObstacles& u, uint64_t now_ns);
  void on_obstacle_model(const nao::ObstacleModel& m, uint64_t now_ns);
  // A team message heard in game mode; `name` from the sender's address (robots.yaml) or
  // "player N". The row is marked as known only from team messages.
  void on_overheard(const std::string& name, const Overheard& m, uint64_t now_ns);
  // Offline by timeout; call often (10 Hz).
  void tick(uint64_t now_ns);

  // The robot whose perception is shown ("" until one is chosen or seen). select() clears the
  // live view; returns false for a name that is not in the table.
  bool select(const std::string& robot);
  std::string selected() const;

  // Snapshot as JSON for the web page; version() grows with every change.
  std::string json(uint64_t now_ns) const;
  uint64_t version() const;
  // Waits until version() > seen or timeout; returns the version.
  uint64_t wait_change(uint64_t seen, int timeout_ms) const;
  // Terminal table (--text).
  std::string text(uint64_t now_ns) const;
  // Match protocol summary: one row per robot.
  std::string protocol_csv() const;
  size_t robot_count() const;
  // True if a robot of that name is in the table and online.
  bool online(const std::string& robot) const;

private:
  struct Robot {
    std::string name;
    std::string writer;
    bool online = false;
    uint64_t last_seen_ns = 0;
    uint64_t first_seen_ns = 0;
    nao::RobotHealth health;
    std::vector<std::string> warning_names;  // sanitized
    // Processes the launcher reports not ready (sanitized name, state name), from RobotHealth.
    std::vector<std::pair<std::string, std::string>> not_ready;
    std::string software_version, config_hash;
    // Protocol.
    bool falls_known = false;
    uint32_t falls_raw = 0;  // last reported counter
    uint32_t falls = 0;      // counted during this session
    uint32_t penalties = 0;
    uint8_t last_penalty = 0;
    uint32_t replacements = 0;
    uint32_t offline_events = 0;
    // Game mode: known only from its team messages (no DDS).
    bool overheard = false;
    Overheard heard;
  };
  struct Live {
    uint64_t thumbnail_ns[2] = {0, 0};
    uint16_t thumb_w[2] = {0, 0}, thumb_h[2] = {0, 0};
    std::vector<uint8_t> thumb_rgb[2];
    uint64_t boundary_ns[2] = {0, 0};
    std::vector<nao::Point2> boundary[2];
    uint64_t visual_ns[2] = {0, 0};
    std::vector<nao::VisualObstacle> visual[2];
    uint64_t us_ns = 0;
    nao::UsObstacles us;
    uint64_t model_ns = 0;
    nao::ObstacleModel model;
  };

  Robot* robot_for(const std::string& name, uint64_t now_ns);
  void set_offline(Robot& r, uint64_t now_ns, const char* why);
  void event(uint64_t now_ns, const Robot& r, const std::string& what, const std::string& detail);
  void changed();
  void evict(const std::string& keep);

  MonitorConfig cfg_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  uint64_t version_ = 0;
  std::map<std::string, Robot> robots_;
  std::string selected_;
  Live live_;
  bool have_game_ = false;
  uint64_t game_ns_ = 0;
  nao::GameState game_;
  std::ofstream protocol_;
};

}  // namespace naostack::monitor
