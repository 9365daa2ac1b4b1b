# field_color (issue 17): the field-colour model per camera (library in services/common/color), as a node.
naostack_library(naostack_field_color_node
  SOURCES node.cpp
  LIBS naostack_color naostack_field_boundary naostack_geometry naostack_runtime)
naostack_node(NAME field_color CLASS naostack::field_color::FieldColorNode
              HEADER services/field_color/node.hpp LIBRARY naostack_field_color_node)
