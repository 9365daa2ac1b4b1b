# End-to-end: the naostack command with real processes, DDS on loopback (domains 160-179).
naostack_test(test_launcher SOURCES test_launcher.cpp LIBS naostack_runtime LABELS integration DOMAIN 161 TIMEOUT 90)
add_dependencies(test_launcher naostack naostack-node)
naostack_test(test_gamecontroller_node SOURCES test_gamecontroller_node.cpp LIBS naostack_gamecontroller
              LABELS integration DOMAIN 162 TIMEOUT 60)
naostack_test(test_deploy_preflight SOURCES test_deploy_preflight.cpp LIBS naostack_runtime
              LABELS integration DOMAIN 163 TIMEOUT 120)
add_dependencies(test_deploy_preflight naostack naostack-node)
