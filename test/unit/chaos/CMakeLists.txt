naostack_test(test_chaos_unit SOURCES test_chaos.cpp LIBS naostack_chaos LABELS unit TIMEOUT 60)
