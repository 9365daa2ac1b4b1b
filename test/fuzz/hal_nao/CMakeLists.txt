# libFuzzer target for the LoLA decoder (configure with clang and -DNAOSTACK_FUZZ=ON; run.sh
# does both). The codec is compiled into the target so it is instrumented too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "test/fuzz/hal_nao: needs clang (libFuzzer); skipped")
  return()
endif()
add_executable(fuzz_lola_decode fuzz_lola_decode.cpp ${CMAKE_SOURCE_DIR}/hal_nao/lola_codec.cpp)
target_include_directories(fuzz_lola_decode PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(fuzz_lola_decode PRIVATE msgpackc-cxx naostack_warnings)
target_compile_options(fuzz_lola_decode PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(fuzz_lola_decode PRIVATE -fsanitize=fuzzer,address,undefined)
