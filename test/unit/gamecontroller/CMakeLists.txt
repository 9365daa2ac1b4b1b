naostack_test(test_gc_protocol SOURCES test_gc_protocol.cpp LIBS naostack_gc_protocol LABELS unit TIMEOUT 30)
