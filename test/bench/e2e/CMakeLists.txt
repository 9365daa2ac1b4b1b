# bench_e2e: the robot side of the sim stack end to end (naostack run with the real processes).
naostack_benchmark(bench_e2e SOURCES bench_e2e.cpp LIBS naostack_runtime naostack_test_support)
target_include_directories(bench_e2e PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(bench_e2e naostack naostack-node naostack-sim)
