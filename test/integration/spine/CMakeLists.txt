naostack_test(spine_integration_test SOURCES spine_test.cpp
              LIBS naostack_topic_nodes naostack_test_support LABELS integration DOMAIN 1 TIMEOUT 240)
add_dependencies(spine_integration_test naostack-node naostack-topic)
