naostack_test(test_us_obstacles SOURCES test_us_grid.cpp test_us_scenarios.cpp
  LIBS naostack_us_obstacles LABELS unit TIMEOUT 60)
# Acceptance on sim scenarios (sim/world sonar, no DDS).
naostack_test(test_us_eval SOURCES test_us_eval.cpp
  LIBS naostack_us_eval naostack_us_obstacles_node LABELS unit TIMEOUT 120)
target_compile_definitions(test_us_eval PRIVATE NAOSTACK_SOURCE_CONFIG="${CMAKE_SOURCE_DIR}/config"
  NAOSTACK_US_SCENARIOS="${CMAKE_SOURCE_DIR}/services/us_obstacles/scenarios")
