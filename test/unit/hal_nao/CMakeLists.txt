naostack_test(test_hal_codec SOURCES test_codec.cpp LIBS naostack_hal LABELS unit TIMEOUT 60)
