# naostack-eval-real on the real images (../shared/realimages beside the project): structure, counts
# and the ground truth's own sanity, not the figures (the detectors change).
naostack_test(test_eval_real_cli SOURCES test_eval_real_cli.cpp
  LIBS naostack_test_support yaml-cpp LABELS integration TIMEOUT 300)
add_dependencies(test_eval_real_cli naostack-eval-real)
target_compile_definitions(test_eval_real_cli PRIVATE NAOSTACK_REALIMAGES="${CMAKE_SOURCE_DIR}/../shared/realimages")
