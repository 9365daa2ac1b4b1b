naostack_test(test_logger_integration
  SOURCES test_logger_process.cpp
  LIBS naostack_logger naostack_test_support naostack_runtime
  LABELS integration DOMAIN 120 TIMEOUT 180)
add_dependencies(test_logger_integration naostack-node)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
naostack_test(test_log_tool
  SOURCES test_log_tool.cpp
  LIBS naostack_logger naostack_test_support naostack_runtime PkgConfig::ZSTD
  LABELS integration DOMAIN 121 TIMEOUT 180)
add_dependencies(test_log_tool naostack-log)
