# The Foxglove bridge's plain parts: foxglove.* messages from naostack samples, the playback
# control request parser.
naostack_test(test_foxglove_messages SOURCES test_foxglove_messages.cpp LIBS naostack_foxglove LABELS unit)
