naostack_test(test_logger_integration
  SOURCES test_logger_process.cpp
  LIBS naostack_logger naostack_test_support naostack_runtime
  LABELS integration DOMAIN 120 TIMEOUT 180)
add_dependencies(test_logger_integration naostack-node)
