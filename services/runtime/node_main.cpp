// naostack-node: runs one node, or several composed on one participant.
//   naostack-node [options] NODE[,NODE...]
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "services/runtime/host.hpp"

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-node [options] NODE[,NODE...]\n"
       "Runs naostack nodes; several names (comma-separated or as separate arguments) are\n"
       "composed in one process on one DDS participant.\n\n"
       "options:\n"
       "  --list               list the nodes this build has\n"
       "  --describe           print each node's inputs, outputs, timers and parameters (as\n"
       "                       recorded when it is constructed; nothing runs) and exit\n"
       "  --json, --markdown   with --describe: as JSON (a list) or as the README section\n"
       "  --robot NAME         robot name (DDS partition); default $NAOSTACK_ROBOT or host name\n"
       "  --domain N           DDS domain id; default $NAOSTACK_DOMAIN or 0\n"
       "  --profile NAME       participant profile of config/qos/naostack.xml: loopback | robot\n"
       "  --config-dir DIR     config folder; default $NAOSTACK_CONFIG_DIR\n"
       "  --overlay DIR        parameter overlays DIR/<node>.yaml (repeatable, applied in order)\n"
       "  --peer ADDR          extra discovery peer (repeatable)\n"
       "  --no-status          do not publish nao/service_status (pattern tests own that topic)\n"
       "  --help               this text\n";
}

// Constructs the nodes on the loopback profile, only to record what they declare.
int describe_nodes(const naostack::runtime::NodeRegistry& registry, naostack::runtime::HostOptions opt,
                   const std::string& format)
{
  using namespace naostack::runtime;
  opt.describe_only = true;
  opt.participant.profile = "loopback";
  if (opt.participant.robot.empty()) opt.participant.robot = "describe";
  try {
    std::vector<NodeDescription> ds;
    {
      Host host(registry, opt);
      for (size_t i = 0; i < host.size(); ++i) ds.push_back(host.node(i).description());
      host.shutdown();
    }
    if (format == "json") {
      std::cout << to_json(ds);
    } else {
      for (const auto& d : ds) std::cout << to_markdown(d) << (format == "text" ? "\n" : "");
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-node: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  using namespace naostack::runtime;
  // Before anything else: a SIGINT/SIGTERM from here on is held until run() takes it, however
  // far the participant and the nodes are (the launcher starts us with them blocked already, so
  // not even one sent during exec is lost). Every DDS thread inherits the mask.
  Host::block_signals();
  NodeRegistry registry;
  register_all_nodes(registry);
  HostOptions opt;
  opt.participant.name = "naostack-node";
  bool describe = false;
  std::string format = "text";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-node: " << a << " needs " << what << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--list") {
      for (const auto& kv : registry.all()) std::cout << kv.first << "\n";
      return 0;
    } else if (a == "--describe") {
      describe = true;
    } else if (a == "--json") {
      format = "json";
    } else if (a == "--markdown") {
      format = "markdown";
    } else if (a == "--robot") {
      opt.participant.robot = value("a name");
    } else if (a == "--domain") {
      opt.participant.domain = std::atoi(value("a number").c_str());
    } else if (a == "--profile") {
      opt.participant.profile = value("a profile name");
    } else if (a == "--config-dir") {
      opt.participant.config_dir = value("a folder");
    } else if (a == "--overlay") {
      opt.overlay_dirs.emplace_back(value("a folder"));
    } else if (a == "--no-status") {
      opt.publish_status = false;
    } else if (a == "--peer") {
      opt.participant.peers.push_back(value("an address"));
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "naostack-node: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    } else {
      size_t pos = 0;
      while (pos <= a.size()) {
        const size_t c = a.find(',', pos);
        const std::string n = a.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
        if (!n.empty()) opt.nodes.push_back(n);
        if (c == std::string::npos) break;
        pos = c + 1;
      }
    }
  }
  if (opt.nodes.empty()) {
    usage(std::cerr);
    return 2;
  }
  if (opt.nodes.size() == 1) opt.participant.name = opt.nodes.front();
  if (describe) return describe_nodes(registry, opt, format);
  try {
    Host host(registry, opt);
    std::cerr << "naostack-node: running";
    for (const auto& n : opt.nodes) std::cerr << " " << n;
    std::cerr << " (robot " << host.participant().robot() << ", domain " << host.participant().domain() << ")\n";
    host.run();
    host.shutdown();
  } catch (const std::exception& e) {
    std::cerr << "naostack-node: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
