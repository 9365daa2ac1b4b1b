naostack_test(test_geometry SOURCES test_geometry.cpp LIBS naostack_geometry LABELS unit TIMEOUT 60)
