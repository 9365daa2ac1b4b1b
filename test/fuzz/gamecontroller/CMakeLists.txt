# Built only with -DNAOSTACK_FUZZ=ON and clang (see run.sh). The parser is compiled into the
# target itself so libFuzzer's coverage instrumentation reaches it.
add_executable(fuzz_gc_parser fuzz_gc_parser.cpp ${CMAKE_SOURCE_DIR}/services/gamecontroller/gc_protocol.cpp)
target_include_directories(fuzz_gc_parser PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(fuzz_gc_parser PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_gc_parser PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_gc_parser PRIVATE naostack_warnings)
