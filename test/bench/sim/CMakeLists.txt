naostack_benchmark(bench_sim SOURCES bench_sim.cpp LIBS naostack_sim_render)
target_compile_definitions(bench_sim PRIVATE NAOSTACK_SOURCE_CONFIG="${CMAKE_SOURCE_DIR}/config")
