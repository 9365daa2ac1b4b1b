// Preflight (`naostack preflight`): go/no-go per robot before a game, from what each robot
// reports on team/health, the deploy manifest on the robot and the team's config (§5.1:
// software that has played before, correct configuration and calibration deployed, robots fully
// operational; §5.2: battery, joint temperatures). Plain C++: the DDS collection is in the
// command, the decision is here.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "deploy/robots.hpp"

namespace naostack::deploy {

// What one robot reported on team/health (the newest sample).
struct HealthReport {
  std::string robot_name;
  int player = 0;
  int team = 0;
  float battery_charge = 0;
  bool battery_charging = false;
  std::array<float, 25> joint_temperature_c{};
  std::string software_version;
  std::string config_hash;
  uint32_t warnings = 0;
  std::vector<std::string> warning_names;
  bool insecure = false;  // the robot runs without DDS Security
  // Field-colour model confidence per camera (upper, lower), NaN where no model reports.
  std::array<float, 2> field_color_confidence{NAN, NAN};
  double age_s = 0;  // since it was received
};

// What `naostack deploy` wrote to the robot (PREFIX/manifest.yaml).
struct Manifest {
  std::string robot;
  int player = 0;
  int team = 0;
  int domain = 0;
  std::string version;
  std::string config_hash;
  std::string calibration_hash;
  std::string deployed_at;
  bool insecure = false;  // deployed with --insecure (no DDS Security)
};
std::optional<Manifest> parse_manifest(const std::string& yaml);
std::string manifest_yaml(const Manifest& m);

struct Verdict {
  std::string robot;
  bool go = true;
  std::vector<std::string> reasons;  // why no-go
  std::vector<std::string> notes;    // informational
  std::string version, config_hash, calibration_hash;
  float battery = -1;
  float hottest_c = -1;
  std::string hottest_joint;
};

struct PreflightInput {
  const RobotsFile* robots = nullptr;
  std::map<std::string, HealthReport> health;                // by robot name
  std::map<std::string, std::optional<Manifest>> manifests;  // by robot name; nullopt: unreadable
  std::map<std::string, std::string> manifest_errors;        // why unreadable
  std::vector<PlayedBuild> played;
  std::map<std::string, std::string> local_calibration_hash;  // of config/robots/<name>/ here
  std::string local_config_hash;                              // of config/ here (without robots/)
  int domain = 0;                                             // the domain preflight listened on
};

std::vector<Verdict> evaluate(const PreflightInput& in);
// The table printed by the command: one line per robot, GO / NO-GO and the reasons.
std::string format(const std::vector<Verdict>& verdicts);

// Joint name in LoLA order (DESIGN.md §6).
const char* joint_name(int i);

// Stable content hashes (FNV-1a 64, hex) of a folder's files (relative path + bytes, sorted),
// skipping paths that start with any of `exclude` (relative). Missing folder: "none".
std::string hash_tree(const std::filesystem::path& dir, const std::vector<std::string>& exclude = {});

}  // namespace naostack::deploy
