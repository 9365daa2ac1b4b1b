# naostack_geometry: NAO V6 kinematics, camera matrix, image <-> field projection (Eigen, no DDS).
naostack_library(naostack_geometry SOURCES geometry.cpp LIBS Eigen3::Eigen)
# naostack_geometry_params: the per-robot extrinsic calibration as declared parameters (camera.yaml).
naostack_library(naostack_geometry_params SOURCES calibration_table.cpp LIBS naostack_geometry naostack_params)
