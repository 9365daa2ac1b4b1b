# deploy: the launcher (stack files, process supervision), robot deployment, preflight, and the
# `naostack` command. Libraries are plain C++ except naostack_launcher_dds (the DDS watcher).
naostack_library(naostack_deploy
  SOURCES stack.cpp supervisor.cpp robots.cpp preflight.cpp robot_deploy.cpp replace.cpp
  LIBS yaml-cpp Threads::Threads)
naostack_library(naostack_launcher_dds SOURCES launcher_dds.cpp LIBS naostack_deploy naostack_runtime)
naostack_executable(naostack SOURCES naostack_main.cpp LIBS naostack_launcher_dds naostack_team_listener)
target_compile_definitions(naostack PRIVATE NAOSTACK_VERSION="${NAOSTACK_GIT_HASH}"
                                            NAOSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
