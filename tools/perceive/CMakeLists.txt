# naostack-perceive: perception on one image, JSON out (field boundary and visual obstacles).
naostack_library(naostack_perceive_io SOURCES image_io.cpp LIBS opencv_core opencv_imgproc opencv_imgcodecs)
# Pose files and the no-pose fallback, shared with naostack-eval-real (tools/eval_real).
naostack_library(naostack_perceive_pose SOURCES pose.cpp LIBS naostack_geometry yaml-cpp)
naostack_executable(naostack-perceive
  SOURCES perceive_main.cpp
  LIBS naostack_perceive_io naostack_perceive_pose naostack_field_boundary_node naostack_visual_obstacles
       naostack_geometry_params naostack_runtime)
