naostack_test(test_visual_obstacles
  SOURCES test_grid.cpp test_height_hands.cpp test_clustering.cpp test_stitching.cpp test_image_space.cpp
  LIBS naostack_visual_obstacles LABELS unit TIMEOUT 120)
# The image-space path on real NAO images from ../shared/realimages (skipped with a message when it is not there).
naostack_test(test_visual_obstacles_real SOURCES test_image_space_real.cpp
  LIBS naostack_visual_obstacles naostack_field_boundary naostack_color naostack_perceive_io naostack_perceive_pose
       naostack_eval_real LABELS unit TIMEOUT 120)
target_compile_definitions(test_visual_obstacles_real PRIVATE NAOSTACK_REALIMAGES="${CMAKE_SOURCE_DIR}/../shared/realimages"
  NAOSTACK_LABELS="${CMAKE_SOURCE_DIR}/tools/eval_real/labels/hulks_unlabelled.yaml")
