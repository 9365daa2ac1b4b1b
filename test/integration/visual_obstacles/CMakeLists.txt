naostack_test(test_visual_obstacles_dds SOURCES test_visual_obstacles_dds.cpp
  LIBS naostack_runtime naostack_sim_render naostack_test_support LABELS integration DOMAIN 100 TIMEOUT 120)
add_dependencies(test_visual_obstacles_dds naostack-node)
naostack_test(test_eval_obstacles SOURCES test_eval_obstacles.cpp LIBS naostack_test_support
  LABELS integration TIMEOUT 200)
target_compile_definitions(test_eval_obstacles PRIVATE NAOSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_eval_obstacles naostack-eval-obstacles)
