# Two hosts in network namespaces (robot, laptop), made by the test itself. Needs root.
naostack_test(interop_two_hosts_test SOURCES two_hosts_test.cpp LIBS naostack_idl naostack_test_support
              LABELS interop DOMAIN 190 TIMEOUT 300)
add_dependencies(interop_two_hosts_test naostack-topic naostack-node naostack-monitor naostack-sim)
