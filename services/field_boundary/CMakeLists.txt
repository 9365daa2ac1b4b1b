# field_boundary (paper §3): the detector library (no DDS), the node, the evaluation tool.
naostack_library(naostack_field_boundary
  SOURCES field_boundary.cpp
  LIBS naostack_color naostack_geometry naostack_params)
naostack_library(naostack_field_boundary_node
  SOURCES node.cpp
  LIBS naostack_field_boundary naostack_runtime)
naostack_node(NAME field_boundary CLASS naostack::field_boundary::FieldBoundaryNode
              HEADER services/field_boundary/node.hpp LIBRARY naostack_field_boundary_node)
naostack_executable(naostack-eval-field-boundary
  SOURCES eval_main.cpp
  LIBS naostack_field_boundary naostack_field_color naostack_sim_render)
