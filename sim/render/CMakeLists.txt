# naostack_sim_render: camera image renderer (YUYV) and per-frame ground truth (no DDS).
naostack_library(naostack_sim_render SOURCES render.cpp LIBS naostack_sim_world)
naostack_executable(naostack-sim-frame SOURCES frame_main.cpp LIBS naostack_sim_render opencv_core opencv_imgproc opencv_imgcodecs)
