# health: robot health to the team laptop (paper §5.2). Library (plain C++) + node `health`.
naostack_library(naostack_health_core
  SOURCES health.cpp
  LIBS naostack_idl naostack_params)
naostack_library(naostack_health
  SOURCES node.cpp
  LIBS naostack_health_core naostack_runtime)
# The software version health reports: the git hash CMake found at configure time.
target_compile_definitions(naostack_health PRIVATE NAOSTACK_GIT_HASH="${NAOSTACK_GIT_HASH}")
naostack_node(NAME health CLASS naostack::health::HealthNode HEADER services/health/node.hpp LIBRARY naostack_health)
