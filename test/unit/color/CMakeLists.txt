naostack_test(test_color SOURCES test_green_classifier.cpp LIBS naostack_color LABELS unit)
