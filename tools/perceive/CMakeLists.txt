# naostack-perceive: perception on one image, JSON out (field boundary; visual obstacles may add a section).
naostack_library(naostack_perceive_io SOURCES image_io.cpp LIBS opencv_core opencv_imgproc opencv_imgcodecs)
naostack_executable(naostack-perceive
  SOURCES perceive_main.cpp
  LIBS naostack_perceive_io naostack_field_boundary_node naostack_visual_obstacles naostack_runtime)
