naostack_test(test_eval_real_truth SOURCES test_eval_real_truth.cpp
  LIBS naostack_eval_real naostack_test_support LABELS unit)
# The labels file and the shared real images, from the source tree (the images are never copied).
target_compile_definitions(test_eval_real_truth PRIVATE
  NAOSTACK_EVAL_REAL_LABELS="${CMAKE_SOURCE_DIR}/tools/eval_real/labels/hulks_unlabelled.yaml"
  NAOSTACK_REALIMAGES="${CMAKE_SOURCE_DIR}/../shared/realimages")
