# Two hosts in network namespaces (robot, laptop), made by the test itself. Needs root.
naostack_test(interop_two_hosts_test SOURCES two_hosts_test.cpp LIBS naostack_idl naostack_test_support
              LABELS interop DOMAIN 190 TIMEOUT 300)
add_dependencies(interop_two_hosts_test naostack-topic naostack-node naostack-monitor naostack-sim)
# Secure by default (issue 23): the deployed robot stack in a robot namespace, the team laptop and
# an intruder on one link (namespaces, bridge and veths made by the test). Needs root.
naostack_test(interop_secure_deploy_test SOURCES secure_deploy_test.cpp LIBS naostack_test_support
              LABELS interop DOMAIN 200 TIMEOUT 900)
add_dependencies(interop_secure_deploy_test naostack naostack-node naostack-topic naostack-monitor naostack-sim
                 naostack-log naostack-cyclone-peer)
