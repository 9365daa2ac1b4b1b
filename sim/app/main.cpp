// naostack-sim: the simulated NAO (cameras, odometry, ground truth, LoLA socket) as one process.
//   naostack-sim [--scenario NAME|FILE] [--lola-socket PATH] [--no-lola] [--domain N] [--robot NAME]
//                [--config-dir DIR] [--overlay DIR]...
// The same node runs under naostack-node as "sim"; the options here are shortcuts that write a
// parameter overlay for config/sim.yaml.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "services/runtime/host.hpp"
#include "sim/app/sim_node.hpp"

namespace {
void usage(std::ostream& o)
{
  o << "usage: naostack-sim [options]\n"
       "  --scenario NAME|FILE  scenario (config/scenarios/NAME.yaml or a file); default from config/sim.yaml\n"
       "  --lola-socket PATH    LoLA socket to serve (default from config/sim.yaml)\n"
       "  --no-lola             do not serve a LoLA socket\n"
       "  --domain N            DDS domain id (default $NAOSTACK_DOMAIN or 0)\n"
       "  --robot NAME          robot name (DDS partition)\n"
       "  --config-dir DIR      config folder (default $NAOSTACK_CONFIG_DIR)\n"
       "  --overlay DIR         parameter overlay DIR/sim.yaml (repeatable)\n";
}
}  // namespace

int main(int argc, char** argv)
{
  using namespace naostack;
  // First: a SIGINT/SIGTERM is held from here on until host.run() takes it (see naostack-node).
  runtime::Host::block_signals();
  runtime::HostOptions opt;
  opt.participant.name = "naostack-sim";
  opt.nodes = {"sim"};
  std::string scenario, socket;
  bool no_lola = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-sim: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--scenario")
      scenario = value();
    else if (a == "--lola-socket")
      socket = value();
    else if (a == "--no-lola")
      no_lola = true;
    else if (a == "--domain")
      opt.participant.domain = std::atoi(value().c_str());
    else if (a == "--robot")
      opt.participant.robot = value();
    else if (a == "--config-dir")
      opt.participant.config_dir = value();
    else if (a == "--overlay")
      opt.overlay_dirs.emplace_back(value());
    else {
      std::cerr << "naostack-sim: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  // Command-line shortcuts become the last overlay.
  std::filesystem::path tmp;
  if (!scenario.empty() || !socket.empty() || no_lola) {
    tmp = std::filesystem::temp_directory_path() / ("naostack-sim-" + std::to_string(getpid()));
    std::filesystem::create_directories(tmp);
    std::ofstream o(tmp / "sim.yaml");
    if (!scenario.empty()) {
      std::filesystem::path p = scenario;
      if (std::filesystem::exists(p)) p = std::filesystem::absolute(p);
      o << "scenario: \"" << p.string() << "\"\n";
    }
    if (!socket.empty() || no_lola) {
      o << "lola:\n";
      if (!socket.empty()) o << "  socket: \"" << socket << "\"\n";
      if (no_lola) o << "  enabled: false\n";
    }
    opt.overlay_dirs.push_back(tmp);
  }
  int rc = 0;
  try {
    runtime::NodeRegistry registry;
    registry.add<sim::SimNode>("sim");
    runtime::Host host(registry, opt);
    std::cerr << "naostack-sim: running\n";
    host.run();
    host.shutdown();
  } catch (const std::exception& e) {
    std::cerr << "naostack-sim: " << e.what() << "\n";
    rc = 1;
  }
  if (!tmp.empty()) std::filesystem::remove_all(tmp);
  return rc;
}
