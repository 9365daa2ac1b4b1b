# field_color (issue 17): the field-colour model per camera (estimation in services/common/color,
# the per-camera tracking here without DDS), and the node around it.
naostack_library(naostack_field_color
  SOURCES tracker.cpp
  LIBS naostack_color naostack_field_boundary naostack_geometry)
naostack_library(naostack_field_color_node
  SOURCES node.cpp
  LIBS naostack_field_color naostack_runtime)
naostack_node(NAME field_color CLASS naostack::field_color::FieldColorNode
              HEADER services/field_color/node.hpp LIBRARY naostack_field_color_node)
