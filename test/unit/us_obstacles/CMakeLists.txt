naostack_test(test_us_obstacles SOURCES test_us_grid.cpp test_us_scenarios.cpp
  LIBS naostack_us_obstacles LABELS unit TIMEOUT 60)
