# naostack-calibrate as a user runs it: a rendered image on disk, a pose file, the overlay written.
naostack_test(test_calibrate_cli SOURCES test_calibrate_cli.cpp
  LIBS naostack_sim_render naostack_perceive_io naostack_geometry_params naostack_test_support opencv_imgcodecs
  LABELS integration TIMEOUT 120)
add_dependencies(test_calibrate_cli naostack-calibrate)
