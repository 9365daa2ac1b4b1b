naostack_test(test_sim_process SOURCES test_sim_process.cpp
  LIBS naostack_runtime naostack_sim_render naostack_test_support msgpackc-cxx
  LABELS integration DOMAIN 42 TIMEOUT 90)
add_dependencies(test_sim_process naostack-sim)
