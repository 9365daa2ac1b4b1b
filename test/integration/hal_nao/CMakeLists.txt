# Separate processes (naostack-lola-sim, naostack-hal), a real Unix socket and real DDS.
naostack_test(test_hal_integration SOURCES test_hal_integration.cpp LIBS naostack_runtime naostack_test_support
  LABELS integration DOMAIN 21 TIMEOUT 180)
add_dependencies(test_hal_integration naostack-hal naostack-lola-sim)
