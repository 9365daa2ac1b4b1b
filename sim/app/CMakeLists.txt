# naostack-sim: the simulated NAO process (cameras, odometry, ground truth, LoLA socket).
naostack_library(naostack_sim_app SOURCES sim_node.cpp LIBS naostack_runtime naostack_sim_render naostack_lola_sim)
naostack_node(NAME sim CLASS naostack::sim::SimNode HEADER sim/app/sim_node.hpp LIBRARY naostack_sim_app)
naostack_executable(naostack-sim SOURCES main.cpp LIBS naostack_sim_app)
