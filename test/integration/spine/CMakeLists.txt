naostack_test(spine_integration_test SOURCES spine_test.cpp
              LIBS naostack_topic_nodes naostack_test_support LABELS integration DOMAIN 1 TIMEOUT 240)
add_dependencies(spine_integration_test naostack-node naostack-topic)
# Loans: a CameraImage written by loan, read zero-copy and as CDR over UDP (its own process:
# intra-process delivery is off for it).
naostack_test(spine_loan_test SOURCES loan_test.cpp
              LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 206 TIMEOUT 90)
# Every node's --describe against its config file, every stack file and every README section.
naostack_test(describe_test SOURCES describe_test.cpp
              LIBS naostack_nodes naostack_deploy naostack_test_support LABELS integration DOMAIN 208 TIMEOUT 300)
add_dependencies(describe_test naostack-node)
# Node::shutdown while handlers that publish are running (issue 20).
naostack_test(spine_shutdown_test SOURCES shutdown_test.cpp
              LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 167 TIMEOUT 120)
