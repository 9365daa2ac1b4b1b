naostack_test(test_us_obstacles_dds SOURCES test_us_obstacles_dds.cpp
  LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 60 TIMEOUT 150)
target_compile_definitions(test_us_obstacles_dds PRIVATE
  NAOSTACK_US_SCENARIOS="${CMAKE_SOURCE_DIR}/services/us_obstacles/scenarios")
add_dependencies(test_us_obstacles_dds naostack-node naostack-lola-sim naostack-sim)
