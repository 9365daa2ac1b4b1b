// Which nodes a host can run, by name. Filled from the naostack_node() calls of every area's
// CMakeLists.txt (see cmake/Naostack.cmake); the launcher's stack file picks from it.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "services/runtime/node.hpp"

namespace naostack::runtime {

class NodeRegistry {
public:
  using Factory = std::function<std::unique_ptr<Node>(NodeContext&)>;
  template <class T> void add(const std::string& name)
  {
    factories_[name] = [](NodeContext& ctx) { return std::unique_ptr<Node>(new T(ctx)); };
  }
  void add(const std::string& name, Factory f) { factories_[name] = std::move(f); }
  const Factory* find(const std::string& name) const
  {
    auto it = factories_.find(name);
    return it == factories_.end() ? nullptr : &it->second;
  }
  const std::map<std::string, Factory>& all() const { return factories_; }

private:
  std::map<std::string, Factory> factories_;
};

// Generated: registers every node of the build.
void register_all_nodes(NodeRegistry& registry);

}  // namespace naostack::runtime
