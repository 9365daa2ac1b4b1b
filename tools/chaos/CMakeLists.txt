# naostack-chaos: the sim stack for N minutes with faults on a seeded schedule (issue 20). The
# schedule and the checks are a library of their own (no DDS, no processes) for the unit tests.
# A LAN of network namespaces (the robot and the laptop as two hosts); the network tests use it too.
naostack_library(naostack_lan SOURCES lan.cpp)
naostack_library(naostack_chaos SOURCES chaos.cpp LIBS naostack_runtime)
naostack_executable(naostack-chaos SOURCES main.cpp LIBS naostack_chaos naostack_lan naostack_logger_core naostack_runtime naostack_idl)
