naostack_test(test_camera_node SOURCES test_camera_node.cpp
  LIBS naostack_camera_node naostack_test_support LABELS integration DOMAIN 43 TIMEOUT 60)
