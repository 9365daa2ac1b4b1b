# visual_obstacles (paper §2.2): the DDS-free detector library, its node and the sim evaluation.
naostack_library(naostack_visual_obstacles
  SOURCES visual_obstacles.cpp clustering.cpp stitching.cpp image_space.cpp params.cpp
  LIBS naostack_geometry naostack_color naostack_params Eigen3::Eigen)
naostack_library(naostack_visual_obstacles_node
  SOURCES node.cpp
  LIBS naostack_visual_obstacles naostack_runtime)
naostack_node(NAME visual_obstacles CLASS naostack::visual_obstacles::VisualObstaclesNode
  HEADER services/visual_obstacles/node.hpp LIBRARY naostack_visual_obstacles_node)
naostack_executable(naostack-eval-obstacles
  SOURCES eval_main.cpp
  LIBS naostack_visual_obstacles naostack_field_boundary naostack_field_color naostack_sim_render naostack_runtime
       opencv_core opencv_imgproc opencv_imgcodecs)
