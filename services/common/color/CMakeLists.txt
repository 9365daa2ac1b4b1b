# naostack_color: the replaceable green classifier (YCbCr table, box or auto-calibrated).
naostack_library(naostack_color SOURCES green_classifier.cpp LIBS naostack_params)
