# Built only with -DNAOSTACK_FUZZ=ON and clang (see run.sh).
add_executable(fuzz_gc_parser fuzz_gc_parser.cpp)
target_compile_options(fuzz_gc_parser PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_gc_parser PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_gc_parser PRIVATE naostack_gc_protocol naostack_warnings)
