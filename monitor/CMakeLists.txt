# monitor: the team laptop's web monitor (paper §5.1-5.2), naostack-monitor.
# The page is monitor/web/index.html, embedded into the binary (cmake re-runs when it changes).
set(MONITOR_HTML ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MONITOR_HTML})
file(READ ${MONITOR_HTML} MONITOR_HTML_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/monitor_index_html.cpp CONTENT
"// Generated from monitor/web/index.html by monitor/CMakeLists.txt.
namespace naostack::monitor {
extern const char* const kIndexHtml;
const char* const kIndexHtml = R\"NAOSTACK_HTML(@MONITOR_HTML_TEXT@)NAOSTACK_HTML\";
}
" @ONLY)

# Debian's libcpp-httplib-dev is the compiled flavour: header plus libcpp-httplib.so.
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(HTTPLIB_LIBRARY cpp-httplib REQUIRED)

naostack_library(naostack_monitor_core
  SOURCES monitor_state.cpp format.cpp
  LIBS naostack_idl naostack_params naostack_health_core)

# The Foxglove WebSocket bridge (monitor/foxglove): Boost.Beast (libboost-dev, header-only) for the
# WebSocket server, nlohmann-json for the protocol's JSON.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
naostack_library(naostack_foxglove
  SOURCES foxglove/ws_server.cpp foxglove/messages.cpp foxglove/derived.cpp foxglove/live_bridge.cpp
          foxglove/log_player.cpp
  LIBS naostack_monitor_core naostack_logger naostack_logger_core naostack_runtime Boost::headers
       nlohmann_json::nlohmann_json Threads::Threads)
naostack_executable(naostack-foxglove SOURCES foxglove/main.cpp LIBS naostack_foxglove)

naostack_executable(naostack-monitor
  SOURCES main.cpp ${CMAKE_BINARY_DIR}/generated/monitor_index_html.cpp
  LIBS naostack_monitor_core naostack_foxglove naostack_runtime naostack_team_listener yaml-cpp ${HTTPLIB_LIBRARY} Threads::Threads)
target_include_directories(naostack-monitor PRIVATE ${HTTPLIB_INCLUDE_DIR})
