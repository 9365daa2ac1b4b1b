naostack_test(spine_integration_test SOURCES spine_test.cpp
              LIBS naostack_topic_nodes naostack_test_support LABELS integration DOMAIN 1 TIMEOUT 240)
add_dependencies(spine_integration_test naostack-node naostack-topic)
# Loans: a CameraImage written by loan, read zero-copy and as CDR over UDP (its own process:
# intra-process delivery is off for it).
naostack_test(spine_loan_test SOURCES loan_test.cpp
              LIBS naostack_runtime naostack_test_support LABELS integration DOMAIN 206 TIMEOUT 90)
