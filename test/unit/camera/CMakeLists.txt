naostack_test(test_camera SOURCES test_camera.cpp LIBS naostack_camera LABELS unit TIMEOUT 60)
