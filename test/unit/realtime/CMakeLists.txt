naostack_test(test_realtime SOURCES test_realtime.cpp LIBS naostack_realtime LABELS unit)
