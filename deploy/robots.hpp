// config/robots.yaml: the team's robots (name, address, player number), the team number, DDS
// domain and network settings, and the preflight thresholds. Read by `naostack deploy` and
// `naostack preflight`. Plain C++ (yaml-cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace naostack::deploy {

class RobotsError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct RobotEntry {
  std::string name;
  std::string address;
  int player = 0;
  bool substitute = false;  // the booted replacement robot at the field (§5.2)
  bool goalkeeper = false;  // robots.yaml `goalkeeper`; default: player 1 that is no substitute
  // The player number the robot is deployed with: a substitute has none (0) until
  // `naostack replace` gives it the number of the robot it replaces (issue 18).
  int deployed_player() const { return substitute ? 0 : player; }
};

struct PreflightLimits {
  double health_wait_s = 3.0;
  double min_battery_charge = 0.5;
  double max_joint_temperature_c = 60.0;
  bool require_manifest = true;
};

struct RobotsFile {
  std::filesystem::path file;
  int team_number = 0;
  int domain = 0;
  std::string subnet;  // "10.0.5.0/24"
  std::string ssh_user = "nao";
  std::string prefix = "/home/nao/naostack";
  std::string install = "systemd";  // systemd | compose
  std::string stack = "stacks/robot.yaml";
  std::filesystem::path played_builds;  // absolute after load
  PreflightLimits preflight;
  std::vector<RobotEntry> robots;
  const RobotEntry* find(const std::string& name) const;
};

RobotsFile load_robots(const std::filesystem::path& file);
RobotsFile parse_robots(const std::string& yaml, const std::filesystem::path& origin);

// Network checks of one robot entry against the file: address is IPv4 and in the subnet,
// unique address and player number. Empty when fine, else each problem.
std::vector<std::string> network_problems(const RobotsFile& f, const RobotEntry& r);

// The record of builds that passed a test game (§5.1: "we almost never start to play an official
// match in which we use software that has never played a match before").
struct PlayedBuild {
  std::string version;
  std::string date;
  std::string note;
};
std::vector<PlayedBuild> load_played(const std::filesystem::path& file);
void append_played(const std::filesystem::path& file, const PlayedBuild& b);
bool was_played(const std::vector<PlayedBuild>& played, const std::string& version);

}  // namespace naostack::deploy
