naostack_test(test_visual_obstacles SOURCES test_visual_obstacles.cpp LIBS naostack_visual_obstacles
  LABELS unit TIMEOUT 120)
