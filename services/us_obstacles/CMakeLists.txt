# us_obstacles: the ultrasound obstacle grid of paper §2.1 (library, no DDS), its node and the
# scenario evaluation tool.
naostack_library(naostack_us_obstacles SOURCES us_obstacles.cpp LIBS naostack_params)
naostack_library(naostack_us_obstacles_node SOURCES node.cpp LIBS naostack_us_obstacles naostack_runtime)
naostack_node(NAME us_obstacles CLASS naostack::us_obstacles::UsObstaclesNode HEADER services/us_obstacles/node.hpp
  LIBRARY naostack_us_obstacles_node)

# Offline evaluation over sim scenarios (no DDS): library for tests, naostack-eval-us prints JSON.
naostack_library(naostack_us_eval SOURCES eval.cpp LIBS naostack_us_obstacles naostack_sim_world)
naostack_executable(naostack-eval-us SOURCES eval_main.cpp LIBS naostack_us_eval naostack_us_obstacles_node)
target_compile_definitions(naostack-eval-us PRIVATE NAOSTACK_US_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
