# The service runtime: participant from a profile, typed endpoints, parameters, status, host.
# Parameters (YAML files, declared tables) without DDS: algorithm libraries, eval tools and unit
# tests read a service's parameters as its node does.
naostack_library(naostack_params SOURCES params.cpp diagnostics.cpp description.cpp LIBS yaml-cpp Threads::Threads)
naostack_library(naostack_runtime
  SOURCES participant.cpp node.cpp host.cpp type_layout.cpp
  LIBS naostack_params naostack_idl yaml-cpp Threads::Threads)
target_compile_definitions(naostack_params PRIVATE NAOSTACK_SOURCE_CONFIG_DIR="${NAOSTACK_CONFIG_DIR}")
