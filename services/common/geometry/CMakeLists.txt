# naostack_geometry: NAO V6 kinematics, camera matrix, image <-> field projection (Eigen, no DDS).
naostack_library(naostack_geometry SOURCES geometry.cpp LIBS Eigen3::Eigen)
