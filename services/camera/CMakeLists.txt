# Camera service: V4L2 capture behind CameraDevice (device.hpp), logic in naostack_camera (no DDS),
# node "camera".
naostack_library(naostack_camera SOURCES camera.cpp v4l2_device.cpp fake_device.cpp LIBS naostack_geometry naostack_geometry_params naostack_params Threads::Threads)
naostack_library(naostack_camera_node SOURCES node.cpp LIBS naostack_camera naostack_runtime)
naostack_node(NAME camera CLASS naostack::camera::CameraNode HEADER services/camera/node.hpp LIBRARY naostack_camera_node)
