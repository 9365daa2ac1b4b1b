# naostack_color: the replaceable green classifier (YCbCr table, box or auto-calibrated) and the
# field-colour model that makes its table from the images (issue 17).
naostack_library(naostack_color SOURCES green_classifier.cpp field_color.cpp LIBS naostack_params)
