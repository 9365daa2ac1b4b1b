// Hosts one or more nodes in one process on one participant (composition), the same code
// whether a node runs alone or with others. Used by naostack-node and by tests.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "services/runtime/node_registry.hpp"

namespace naostack::runtime {

struct HostOptions {
  ParticipantOptions participant;
  std::vector<std::string> nodes;
  // Per-node parameter overlays: <dir>/<node>.yaml, applied in order over config/<node>.yaml.
  std::vector<std::filesystem::path> overlay_dirs;
  bool publish_status = true;
  // Construct the nodes only to record what they declare (naostack-node --describe).
  bool describe_only = false;
};

class Host {
public:
  // Creates the participant and every node; throws (ParamError, std::runtime_error) with a
  // message naming what is wrong, before anything runs.
  Host(const NodeRegistry& registry, const HostOptions& options);
  ~Host();

  Participant& participant() { return *participant_; }
  Node& node(size_t i) { return *nodes_.at(i).node; }
  size_t size() const { return nodes_.size(); }
  // Blocks until SIGINT/SIGTERM or stop().
  void run();
  void stop() { stop_ = true; }
  // Shuts nodes down in reverse order of start.
  void shutdown();

  // Blocks SIGINT and SIGTERM in the calling thread (call before any thread starts, so every
  // DDS thread inherits it and run() gets the signal).
  static void block_signals();

private:
  struct Entry {
    std::unique_ptr<Params> params;
    std::unique_ptr<NodeContext> ctx;
    std::unique_ptr<Node> node;
  };
  std::unique_ptr<Participant> participant_;
  std::vector<Entry> nodes_;
  std::atomic<bool> stop_{false};
};

// Params for node `name`: config/<name>.yaml plus overlays; an absent base file gives empty
// params (every get() then fails naming the file).
Params load_node_params(const std::string& name, const std::filesystem::path& config_dir,
                        const std::vector<std::filesystem::path>& overlay_dirs);

}  // namespace naostack::runtime
