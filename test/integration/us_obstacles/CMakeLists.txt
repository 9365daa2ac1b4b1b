naostack_test(test_us_obstacles_dds SOURCES test_us_obstacles_dds.cpp
  LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 60 TIMEOUT 120)
add_dependencies(test_us_obstacles_dds naostack-node naostack-lola-sim)
