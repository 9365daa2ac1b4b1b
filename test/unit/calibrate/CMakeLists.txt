naostack_test(test_calibration SOURCES test_calibration.cpp
  LIBS naostack_calibration naostack_sim_render naostack_test_support LABELS unit TIMEOUT 300)
