naostack_test(test_health_unit SOURCES test_health_system.cpp test_health_aggregator.cpp test_health_launcher.cpp LIBS naostack_health_core naostack_test_support LABELS unit TIMEOUT 30)
# The laptop monitor's state (monitor/), same area (issue 8).
naostack_test(test_monitor_state SOURCES test_monitor_state.cpp LIBS naostack_monitor_core LABELS unit TIMEOUT 30)
