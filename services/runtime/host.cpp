#include "services/runtime/host.hpp"

#include <csignal>
#include <ctime>
#include <stdexcept>

namespace naostack::runtime {

Params load_node_params(const std::string& name, const std::filesystem::path& config_dir,
                        const std::vector<std::filesystem::path>& overlay_dirs)
{
  const auto base = config_dir / (name + ".yaml");
  std::vector<std::filesystem::path> overlays;
  for (const auto& d : overlay_dirs) {
    const auto f = d / (name + ".yaml");
    if (std::filesystem::exists(f)) overlays.push_back(f);
  }
  if (!std::filesystem::exists(base)) {
    if (!overlays.empty()) {
      throw ParamError(overlays.front().string(), "",
                       "overlay for node " + name + " without a base file " + base.string());
    }
    return Params::from_string("", base.string());
  }
  return Params::load(base, overlays);
}

Host::Host(const NodeRegistry& registry, const HostOptions& options)
{
  for (const auto& n : options.nodes) {
    if (!registry.find(n)) {
      std::string known;
      for (const auto& kv : registry.all()) known += " " + kv.first;
      throw std::runtime_error("unknown node '" + n + "'; known:" + known);
    }
  }
  participant_ = std::make_unique<Participant>(options.participant);
  const auto dir = options.participant.config_dir.empty() ? config_dir() : options.participant.config_dir;
  try {
    for (const auto& n : options.nodes) {
      Entry e;
      e.params = std::make_unique<Params>(load_node_params(n, dir, options.overlay_dirs));
      e.ctx = std::make_unique<NodeContext>(
          NodeContext{*participant_, *e.params, n, options.publish_status, options.describe_only});
      e.node = (*registry.find(n))(*e.ctx);
      e.params->check_all_used();
      nodes_.push_back(std::move(e));
    }
  } catch (...) {
    shutdown();
    throw;
  }
}

Host::~Host()
{
  shutdown();
  participant_.reset();
}

void Host::shutdown()
{
  for (auto it = nodes_.rbegin(); it != nodes_.rend(); ++it) {
    if (it->node) it->node->shutdown();
  }
  while (!nodes_.empty()) {
    nodes_.pop_back();
  }
}

void Host::block_signals()
{
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void Host::run()
{
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  const timespec tick{0, 100 * 1000 * 1000};
  while (!stop_) {
    if (sigtimedwait(&set, nullptr, &tick) > 0) break;
  }
}

}  // namespace naostack::runtime
