naostack_test(test_field_boundary_dds SOURCES test_field_boundary_dds.cpp
  LIBS naostack_field_boundary_node naostack_sim_render naostack_test_support
  LABELS integration DOMAIN 80 TIMEOUT 120)
target_compile_definitions(test_field_boundary_dds PRIVATE NAOSTACK_CONFIG="${CMAKE_SOURCE_DIR}/config")
