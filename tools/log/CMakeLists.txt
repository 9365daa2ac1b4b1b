# naostack-log: info, export (PNG frames / MJPG video with overlays), replay on DDS, MCAP.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
naostack_library(naostack_log_tool
  SOURCES log_tool.cpp mcap_writer.cpp
  LIBS naostack_logger naostack_logger_core naostack_runtime opencv_core opencv_imgproc opencv_imgcodecs
       opencv_videoio PkgConfig::ZSTD ZLIB::ZLIB)
target_include_directories(naostack_log_tool PUBLIC ${OpenCV_INCLUDE_DIRS})
naostack_executable(naostack-log SOURCES main.cpp LIBS naostack_log_tool)
