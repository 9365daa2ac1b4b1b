# libFuzzer target for the team message parser (NAOSTACK_FUZZ=ON, clang; run.sh builds and runs
# it). The library's sources are compiled into the target so the coverage instrumentation reaches them.
set(TEAM_COMM_SRC ${CMAKE_SOURCE_DIR}/services/team_comm)
add_executable(fuzz_team_message fuzz_team_message.cpp ${TEAM_COMM_SRC}/message.cpp ${TEAM_COMM_SRC}/tracker.cpp)
target_include_directories(fuzz_team_message PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(fuzz_team_message PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_team_message PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_team_message PRIVATE naostack_warnings)
