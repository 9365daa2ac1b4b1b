# us_obstacles: the ultrasound obstacle grid of paper §2.1 (library, no DDS), its node and the
# scenario evaluation tool.
naostack_library(naostack_us_obstacles SOURCES us_obstacles.cpp)
