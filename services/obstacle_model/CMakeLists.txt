# obstacle_model: sonar, vision, bumpers and arm contact fused into tracked obstacles (paper §2).
naostack_library(naostack_obstacle_model
  SOURCES obstacle_model.cpp
  LIBS naostack_geometry naostack_params Eigen3::Eigen)
naostack_library(naostack_obstacle_model_node
  SOURCES node.cpp
  LIBS naostack_obstacle_model naostack_runtime)
naostack_node(NAME obstacle_model CLASS naostack::obstacle_model::ObstacleModelNode
  HEADER services/obstacle_model/node.hpp LIBRARY naostack_obstacle_model_node)
