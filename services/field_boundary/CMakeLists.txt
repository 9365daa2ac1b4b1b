# field_boundary (paper §3): the detector library (no DDS), the node, the evaluation tool.
naostack_library(naostack_field_boundary
  SOURCES field_boundary.cpp
  LIBS naostack_color naostack_geometry)
