# hal_nao: LoLA codec, cycle, safety sequence (naostack_hal, no DDS) and the node (naostack_hal_node).
naostack_library(naostack_hal
  SOURCES lola_codec.cpp safety.cpp lola_bridge.cpp
  LIBS msgpackc-cxx naostack_realtime naostack_params Threads::Threads)
naostack_library(naostack_hal_node
  SOURCES node.cpp
  LIBS naostack_hal naostack_runtime)
naostack_node(NAME hal_nao CLASS naostack::hal_nao::HalNode HEADER hal_nao/node.hpp LIBRARY naostack_hal_node)
# The same host as naostack-node with only hal_nao registered: tests and benches do not depend
# on every other area building.
naostack_executable(naostack-hal
  SOURCES ${CMAKE_SOURCE_DIR}/services/runtime/node_main.cpp hal_registry.cpp
  LIBS naostack_hal_node)
