# The Foxglove bridge's acceptance tests: Foxglove's npm client and decoders (foxglove_check.mjs,
# package.json here; scripts/test.sh runs npm ci) against naostack-foxglove / naostack-monitor
# --foxglove with real DDS publishers on the loopback profile.
naostack_test(test_foxglove SOURCES test_foxglove.cpp
  LIBS naostack_test_support naostack_logger naostack_logger_core naostack_idl Threads::Threads
  LABELS integration DOMAIN 214 TIMEOUT 240)
target_include_directories(test_foxglove PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_foxglove PRIVATE NAOSTACK_FOXGLOVE_CHECK_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(test_foxglove naostack-foxglove naostack-monitor naostack-sim naostack-sim-robots)
