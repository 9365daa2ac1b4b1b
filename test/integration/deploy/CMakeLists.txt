# End-to-end: the naostack command with real processes, DDS on loopback (domains 160-179).
naostack_test(test_launcher SOURCES test_launcher.cpp LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 161 TIMEOUT 90)
add_dependencies(test_launcher naostack naostack-node)
naostack_test(test_gamecontroller_node SOURCES test_gamecontroller_node.cpp LIBS naostack_gamecontroller naostack_identity_node
              LABELS integration DOMAIN 162 TIMEOUT 60)
naostack_test(test_deploy_preflight SOURCES test_deploy_preflight.cpp LIBS naostack_runtime naostack_test_support
              LABELS integration DOMAIN 163 TIMEOUT 120)
add_dependencies(test_deploy_preflight naostack naostack-node)
# Container files validated offline (docker-compose config, dockerfilelint, systemd-analyze);
# skipped (77) with the install command when a tool is missing.
add_test(NAME deploy_validate COMMAND sh ${CMAKE_SOURCE_DIR}/deploy/validate.sh)
set_tests_properties(deploy_validate PROPERTIES LABELS integration TIMEOUT 60 SKIP_RETURN_CODE 77
                     ENVIRONMENT "NAOSTACK_VALIDATE_SKIP_MISSING=1")
# Every stack file: no actuator topic reader on a network profile (issue 23), from the readers
# each process really creates.
naostack_test(test_stack_profiles SOURCES test_stack_profiles.cpp LIBS naostack_deploy naostack_runtime
              naostack_test_support LABELS integration DOMAIN 164 TIMEOUT 120)
add_dependencies(test_stack_profiles naostack-node)
# Issue 20: every process of config/stacks/sim.yaml stopped 20 times at seeded random moments of
# its start-up exits 0; so does `naostack run`, which reports a child's abort as a crash.
naostack_test(stack_shutdown_test SOURCES test_stack_shutdown.cpp LIBS naostack_deploy naostack_test_support
              LABELS integration DOMAIN 165 TIMEOUT 300)
add_dependencies(stack_shutdown_test naostack naostack-node naostack-sim naostack-monitor)
# Issue 18: a deployed substitute takes a player number at run time (naostack replace).
naostack_test(test_replace SOURCES test_replace.cpp LIBS naostack_test_support LABELS integration DOMAIN 168 TIMEOUT 300)
add_dependencies(test_replace naostack naostack-node naostack-topic naostack-gc-sim)
