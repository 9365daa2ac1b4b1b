naostack_test(test_logger_unit
  SOURCES test_thumbnail.cpp test_ring.cpp test_log_file.cpp test_cdr_image.cpp test_logger_core.cpp
  LIBS naostack_logger_core naostack_idl naostack_test_support
  LABELS unit
  TIMEOUT 120)
