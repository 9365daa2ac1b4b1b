# bench_foxglove: the Foxglove bridge's added latency and CPU (naostack-foxglove as a process).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
naostack_benchmark(bench_foxglove SOURCES bench_foxglove.cpp
  LIBS naostack_runtime naostack_idl naostack_test_support Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(bench_foxglove PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(bench_foxglove naostack-foxglove)
