// naostack-hal: the node host (services/runtime/node_main.cpp) with only the hal_nao node, so
// hal_nao runs (and its tests run) without building every other area's nodes. On the robot
// `naostack-node hal_nao` is the same thing.
#include "hal_nao/node.hpp"
#include "services/runtime/node_registry.hpp"

namespace naostack::runtime {
void register_all_nodes(NodeRegistry& registry)
{
  registry.add<naostack::hal_nao::HalNode>("hal_nao");
}
}  // namespace naostack::runtime
