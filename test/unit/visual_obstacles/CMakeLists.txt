naostack_test(test_visual_obstacles
  SOURCES test_grid.cpp test_height_hands.cpp test_clustering.cpp test_stitching.cpp
  LIBS naostack_visual_obstacles LABELS unit TIMEOUT 120)
