# The Cyclone DDS side of the interop tests: a peer process built from the same IDL with idlc.
find_package(tinyxml2 REQUIRED)
naostack_library(naostack_cyclone_qos SOURCES cyclone_qos.cpp LIBS CycloneDDS::ddsc tinyxml2::tinyxml2)
naostack_executable(naostack-cyclone-peer SOURCES cyclone_peer.cpp LIBS naostack_idl_cyclone naostack_cyclone_qos)
