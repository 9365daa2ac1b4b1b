naostack_benchmark(bench_thumbnail SOURCES bench_thumbnail.cpp
  LIBS naostack_logger_core opencv_core opencv_imgproc)
naostack_benchmark(bench_logger SOURCES bench_logger.cpp
  LIBS naostack_logger_core naostack_idl)
