# logger (paper §4): plain C++ libraries (ring, thumbnails, log files) and the DDS node.
naostack_library(naostack_logger_core
  SOURCES crc32c.cpp thumbnail.cpp ring_buffer.cpp log_format.cpp log_writer.cpp log_reader.cpp
          cdr_image.cpp logger_core.cpp
  LIBS Snappy::snappy Threads::Threads)
