// naostack-eval-us: runs the ultrasound obstacle grid over sim scenarios offline and prints JSON
// per scenario: per heard obstacle the median position error, detection delay, how long it was
// kept after leaving the cones; false obstacles per minute.
//   naostack-eval-us [--config-dir DIR] [--overlay DIR] [--match-m M] [--duration S] SCENARIO...
// SCENARIO: a file, or a name looked up in <config>/scenarios/ and services/us_obstacles/scenarios/.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "services/runtime/host.hpp"
#include "services/runtime/participant.hpp"
#include "services/us_obstacles/eval.hpp"
#include "services/us_obstacles/node.hpp"

#ifndef NAOSTACK_US_SCENARIOS
#define NAOSTACK_US_SCENARIOS ""
#endif

namespace fs = std::filesystem;
using namespace naostack;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-eval-us [options] SCENARIO...\n"
       "Runs the ultrasound obstacle grid (config/us_obstacles.yaml) over sim scenarios and prints\n"
       "one JSON object per scenario (a JSON array for several).\n\n"
       "  --config-dir DIR   config folder (default $NAOSTACK_CONFIG_DIR or the source tree's)\n"
       "  --overlay DIR      parameter overlay DIR/us_obstacles.yaml (repeatable)\n"
       "  --match-m M        a reported obstacle within M of a true one matches it (default 0.3)\n"
       "  --duration S       simulate S seconds instead of the scenario's duration\n"
       "SCENARIO: a .yaml file, or a name in <config>/scenarios/ or services/us_obstacles/scenarios/\n";
}

fs::path find_scenario(const std::string& name, const fs::path& config_dir)
{
  if (fs::exists(name)) return name;
  for (const fs::path& dir : {config_dir / "scenarios", fs::path(NAOSTACK_US_SCENARIOS)}) {
    for (const char* ext : {"", ".yaml"}) {
      const fs::path p = dir / (name + std::string(ext));
      if (!dir.empty() && fs::exists(p)) return p;
    }
  }
  throw std::runtime_error("no scenario '" + name + "' (not a file, not in " + (config_dir / "scenarios").string() +
                           " or " + NAOSTACK_US_SCENARIOS + ")");
}

}  // namespace

int main(int argc, char** argv)
{
  fs::path config_dir;
  std::vector<fs::path> overlays;
  us_obstacles::EvalOptions opt;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-eval-us: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--config-dir") {
      config_dir = value();
    } else if (a == "--overlay") {
      overlays.emplace_back(value());
    } else if (a == "--match-m") {
      opt.match_m = std::stod(value());
    } else if (a == "--duration") {
      opt.duration_s = std::stod(value());
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "naostack-eval-us: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    } else {
      names.push_back(a);
    }
  }
  if (names.empty()) {
    usage(std::cerr);
    return 2;
  }
  try {
    if (config_dir.empty()) config_dir = runtime::config_dir();
    const runtime::Params params = runtime::load_node_params("us_obstacles", config_dir, overlays);
    // The node's own table: the grid's parameters and its sonar rate, checked as on the robot.
    const us_obstacles::NodeParams node = us_obstacles::node_table().read(params);
    const us_obstacles::Config& config = node.grid;
    opt.frames_per_measurement = node.frames_per_measurement;
    opt.sonar = sim::sim_sonar(config_dir);
    if (names.size() > 1) std::cout << "[\n";
    for (size_t i = 0; i < names.size(); ++i) {
      const auto scenario = sim::load_scenario(find_scenario(names[i], config_dir));
      std::cout << us_obstacles::evaluate(scenario, config, opt).to_json() << (i + 1 < names.size() ? ",\n" : "\n");
    }
    if (names.size() > 1) std::cout << "]\n";
  } catch (const std::exception& e) {
    std::cerr << "naostack-eval-us: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
