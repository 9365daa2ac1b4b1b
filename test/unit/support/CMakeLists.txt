# test/support itself: the Process every integration test starts its services with.
naostack_test(test_support SOURCES test_process.cpp LIBS naostack_test_support LABELS unit TIMEOUT 60)
