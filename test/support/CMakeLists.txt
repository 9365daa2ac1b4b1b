# Shared by tests: child processes, temp folders, polling (test/support/process.hpp); gtest for
# printing a child's output when the test that ran it failed.
naostack_library(naostack_test_support SOURCES process.cpp LIBS naostack_lan GTest::gtest)
