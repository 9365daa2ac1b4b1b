# visual_obstacles (paper §2.2): the DDS-free detector library, its node and the sim evaluation.
naostack_library(naostack_visual_obstacles
  SOURCES visual_obstacles.cpp
  LIBS naostack_geometry naostack_color Eigen3::Eigen)
