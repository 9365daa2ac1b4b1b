naostack_test(test_color SOURCES test_green_classifier.cpp LIBS naostack_color LABELS unit)
# On real NAO images from ../shared/realimages (skipped with a message when it is not there).
naostack_test(test_field_color SOURCES test_field_color.cpp
  LIBS naostack_color naostack_field_boundary naostack_perceive_io naostack_perceive_pose naostack_eval_real LABELS unit)
target_compile_definitions(test_field_color PRIVATE NAOSTACK_REALIMAGES="${CMAKE_SOURCE_DIR}/../shared/realimages"
  NAOSTACK_LABELS="${CMAKE_SOURCE_DIR}/tools/eval_real/labels/hulks_unlabelled.yaml")
