# Interop: every topic type both ways between Fast DDS and Cyclone DDS (test/interop/cyclone is the peer).
naostack_test(interop_types_test SOURCES interop_types_test.cpp LIBS naostack_test_support
              LABELS interop DOMAIN 180 TIMEOUT 300)
add_dependencies(interop_types_test naostack-cyclone-peer naostack-node naostack-topic)
