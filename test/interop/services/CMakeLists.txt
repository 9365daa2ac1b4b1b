# naostack services (hal_nao with the LoLA simulator, field_boundary) against Cyclone DDS.
naostack_test(interop_services_test SOURCES interop_services_test.cpp LIBS naostack_test_support
              LABELS interop DOMAIN 184 TIMEOUT 300)
add_dependencies(interop_services_test naostack-node naostack-lola-sim naostack-cyclone-peer)
