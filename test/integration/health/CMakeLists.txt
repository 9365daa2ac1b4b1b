naostack_test(test_health_node SOURCES test_health_node.cpp LIBS naostack_runtime naostack_health_core
  LABELS integration DOMAIN 140 TIMEOUT 90)
target_compile_definitions(test_health_node PRIVATE NAOSTACK_GIT_HASH="${NAOSTACK_GIT_HASH}")
add_dependencies(test_health_node naostack-node)
