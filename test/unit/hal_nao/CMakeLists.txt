naostack_test(test_hal_codec SOURCES test_codec.cpp LIBS naostack_hal LABELS unit TIMEOUT 60)
naostack_test(test_hal_safety SOURCES test_safety.cpp LIBS naostack_hal LABELS unit TIMEOUT 60)
# Real Unix sockets against the in-process LoLA simulator, no DDS.
naostack_test(test_hal_bridge SOURCES test_bridge.cpp LIBS naostack_hal naostack_lola_sim naostack_test_support LABELS unit TIMEOUT 90)
naostack_test(test_lola_sim SOURCES test_lola_sim.cpp LIBS naostack_hal naostack_lola_sim naostack_test_support LABELS unit TIMEOUT 60)
# Its last case runs the node over real Fast DDS (its own domain).
naostack_test(test_hal_no_alloc SOURCES test_no_alloc.cpp LIBS naostack_hal_node naostack_lola_sim naostack_test_support LABELS unit TIMEOUT 60 DOMAIN 205)
