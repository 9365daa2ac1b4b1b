# naostack_sim_world: field, robots, ball, scenarios, sonar from the world (no DDS).
naostack_library(naostack_sim_world SOURCES world.cpp LIBS naostack_geometry naostack_params yaml-cpp)
