# The service runtime: participant from a profile, typed endpoints, parameters, status, host.
naostack_library(naostack_runtime
  SOURCES params.cpp participant.cpp node.cpp host.cpp type_layout.cpp
  LIBS naostack_idl yaml-cpp Threads::Threads)
target_compile_definitions(naostack_runtime PRIVATE NAOSTACK_SOURCE_CONFIG_DIR="${NAOSTACK_CONFIG_DIR}")
