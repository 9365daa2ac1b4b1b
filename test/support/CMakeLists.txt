# Shared by tests: child processes, temp folders, polling (test/support/process.hpp).
naostack_library(naostack_test_support SOURCES process.cpp)
