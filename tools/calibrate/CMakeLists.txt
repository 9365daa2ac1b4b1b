# naostack-calibrate: per-robot camera extrinsic calibration from images of the field taken at a
# known place (docs/camera_calibration.md). The fit is naostack_calibration (no DDS).
naostack_library(naostack_calibration
  SOURCES calibration.cpp
  LIBS naostack_eval_real naostack_field_boundary naostack_geometry naostack_geometry_params naostack_params)
naostack_executable(naostack-calibrate
  SOURCES calibrate_main.cpp
  LIBS naostack_calibration naostack_perceive_io naostack_perceive_pose yaml-cpp opencv_imgcodecs opencv_imgproc)
