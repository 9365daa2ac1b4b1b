naostack_test(test_health_unit SOURCES test_health.cpp LIBS naostack_health_core LABELS unit TIMEOUT 30)
