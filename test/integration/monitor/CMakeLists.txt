# Monitor integration tests: naostack-monitor against simulated robots (naostack-sim-robots, one
# DDS participant per robot in its own partition) over Fast DDS on loopback; and the browser test.
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(HTTPLIB_LIBRARY cpp-httplib REQUIRED)

naostack_executable(naostack-sim-robots SOURCES sim_robots.cpp LIBS naostack_runtime)

naostack_test(test_monitor_dds SOURCES test_monitor_dds.cpp LIBS ${HTTPLIB_LIBRARY} Threads::Threads
  LABELS integration DOMAIN 141 TIMEOUT 150)
target_include_directories(test_monitor_dds PRIVATE ${HTTPLIB_INCLUDE_DIR} ${CMAKE_SOURCE_DIR})
add_dependencies(test_monitor_dds naostack-monitor naostack-sim-robots)
