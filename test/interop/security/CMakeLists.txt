# DDS Security: team certificates, unauthorised readers and writers, Cyclone secure interop.
naostack_test(interop_security_test SOURCES security_test.cpp LIBS naostack_test_support
              LABELS interop DOMAIN 196 TIMEOUT 300)
add_dependencies(interop_security_test naostack-topic naostack-cyclone-peer)
