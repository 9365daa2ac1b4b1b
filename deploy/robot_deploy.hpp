// `naostack deploy`: build, stage, copy to each robot (rsync over ssh, or into a local target
// directory for tests and for preparing an SD card), install the systemd units or the compose
// file, set robot name, player number and team, restart. The plan is data (tested without
// running it); run_deploy() executes it.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "deploy/preflight.hpp"
#include "deploy/robots.hpp"

namespace naostack::deploy {

struct DeployOptions {
  std::filesystem::path source_dir;  // the repository (deploy/ files)
  std::filesystem::path config_dir;  // config/ to deploy
  std::filesystem::path build_dir;   // binaries in build_dir/bin
  std::filesystem::path target_dir;  // non-empty: install into target_dir/<robot>/ on this machine
  std::vector<std::string> robots;   // empty: every robot of the file
  bool build = true;
  bool restart = true;
  bool dry_run = false;
  // DDS Security (issue 23): on unless insecure. The team's material (CA, governance, every
  // robot's and the laptop's identity and permissions) lives in security_dir, made or completed
  // by scripts/make-team-certs.sh; each robot gets its own identity only. Empty: the default,
  // default_security_dir().
  bool insecure = false;
  std::filesystem::path security_dir;
  std::string version;      // the build's version (NAOSTACK_GIT_HASH)
  std::string deployed_at;  // UTC time stamp, for the manifest
};

struct Step {
  std::string what;
  std::vector<std::string> argv;
  std::map<std::string, std::string> env;  // added to the environment
};

struct RobotPlan {
  RobotEntry robot;
  std::filesystem::path stage;  // build_dir/deploy-stage/<robot>
  std::string prefix;           // where it lands: target_dir/<robot> or robots.yaml prefix
  std::string destination;      // rsync destination
  Manifest manifest;
  std::map<std::string, std::string> env;  // identity/robot.env
  std::vector<Step> steps;                 // copy, install (+restart)
};

// The build step shared by all robots.
Step build_step(const DeployOptions& o);
// Where the team's security material is kept on the laptop:
// ${XDG_CONFIG_HOME:-$HOME/.config}/naostack/team<N>-security.
std::filesystem::path default_security_dir(const RobotsFile& robots);
// The laptop's identity name in it.
inline constexpr const char* kLaptopIdentity = "laptop";
// Makes or completes the team's material (scripts/make-team-certs.sh: the CA and existing
// identities are kept). Not with insecure.
Step certificates_step(const RobotsFile& robots, const DeployOptions& o);
// Per robot: what is staged and the commands to copy and install it. Throws RobotsError for an
// unknown robot name.
std::vector<RobotPlan> plan_deploy(const RobotsFile& robots, const DeployOptions& o);
// Writes the staging folder of one robot (binaries, config, deploy files, identity overlay,
// robot.env, manifest.yaml).
void stage(const RobotPlan& plan, const RobotsFile& robots, const DeployOptions& o);
// Runs build (once), then stage + steps for each robot; prints each command. 0 when every robot
// was deployed.
int run_deploy(const RobotsFile& robots, const DeployOptions& o, std::ostream& log);

// Runs argv (with extra env) and waits; returns the exit status (127: not found).
int run_command(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});
// Runs argv and returns its stdout (empty on failure).
std::string capture(const std::vector<std::string>& argv, int* status = nullptr);
std::string shell_quote(const std::vector<std::string>& argv);

}  // namespace naostack::deploy
