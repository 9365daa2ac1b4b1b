# naostack-eval-real: field boundary and visual obstacles on the real images of ../shared/realimages
# against the ground truth of README.md (masks, hand-made labels, projected field). No DDS.
naostack_library(naostack_eval_real
  SOURCES ground_truth.cpp labels.cpp uva.cpp
  LIBS naostack_perceive_pose naostack_geometry yaml-cpp opencv_core opencv_imgproc)
naostack_executable(naostack-eval-real
  SOURCES eval_real_main.cpp
  LIBS naostack_eval_real naostack_perceive_io naostack_perceive_pose naostack_field_boundary
       naostack_visual_obstacles naostack_geometry naostack_params opencv_imgcodecs)
# Defaults for --data (the shared folder beside the project) and --labels, from the source tree.
target_compile_definitions(naostack-eval-real PRIVATE NAOSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
