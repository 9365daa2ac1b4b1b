naostack_test(test_field_boundary_dds SOURCES test_field_boundary_dds.cpp
  LIBS naostack_field_boundary_node naostack_field_color_node naostack_sim_render naostack_test_support
  LABELS integration DOMAIN 80 TIMEOUT 120)
target_compile_definitions(test_field_boundary_dds PRIVATE NAOSTACK_CONFIG="${CMAKE_SOURCE_DIR}/config")
naostack_test(test_perceive_cli SOURCES test_perceive_cli.cpp
  LIBS naostack_perceive_io naostack_test_support LABELS integration TIMEOUT 60)
add_dependencies(test_perceive_cli naostack-perceive)
# With the sim process (sim/app): only when the build has it.
if(TARGET naostack-sim)
  naostack_test(test_field_boundary_sim SOURCES test_field_boundary_sim.cpp
    LIBS naostack_field_boundary_node naostack_test_support LABELS integration DOMAIN 81 TIMEOUT 120)
  add_dependencies(test_field_boundary_sim naostack-sim)
endif()
