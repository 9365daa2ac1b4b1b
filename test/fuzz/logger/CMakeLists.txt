# libFuzzer target for the log reader (NAOSTACK_FUZZ=ON, clang). run.sh builds and runs it.
set(LOGGER_SRC ${CMAKE_SOURCE_DIR}/services/logger)
add_executable(fuzz_log_reader fuzz_log_reader.cpp ${LOGGER_SRC}/log_reader.cpp ${LOGGER_SRC}/log_writer.cpp
               ${LOGGER_SRC}/log_format.cpp ${LOGGER_SRC}/crc32c.cpp)
target_include_directories(fuzz_log_reader PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(fuzz_log_reader PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_log_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_log_reader PRIVATE Snappy::snappy naostack_warnings)
