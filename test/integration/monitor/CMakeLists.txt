# Monitor integration tests: naostack-monitor against simulated robots (naostack-sim-robots, one
# DDS participant per robot in its own partition) over Fast DDS on loopback; and the browser test.
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(HTTPLIB_LIBRARY cpp-httplib REQUIRED)

naostack_executable(naostack-sim-robots SOURCES sim_robots.cpp LIBS naostack_runtime)

naostack_test(test_monitor_dds SOURCES test_monitor_dds.cpp LIBS ${HTTPLIB_LIBRARY} naostack_test_support Threads::Threads
  LABELS integration DOMAIN 141 TIMEOUT 150)
target_include_directories(test_monitor_dds PRIVATE ${HTTPLIB_INCLUDE_DIR} ${CMAKE_SOURCE_DIR})
add_dependencies(test_monitor_dds naostack-monitor naostack-sim-robots)

# Screenshots land in the build tree (docs/images/monitor*.png are copies of one run).
naostack_test(test_monitor_browser SOURCES test_monitor_browser.cpp LIBS ${HTTPLIB_LIBRARY} naostack_test_support Threads::Threads
  LABELS integration DOMAIN 142 TIMEOUT 180)
target_include_directories(test_monitor_browser PRIVATE ${HTTPLIB_INCLUDE_DIR} ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_monitor_browser PRIVATE
  NAOSTACK_BROWSER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/browser_check.mjs"
  NAOSTACK_SCREENSHOT_DIR="${CMAKE_BINARY_DIR}/screenshots")
add_dependencies(test_monitor_browser naostack-monitor naostack-sim-robots)
