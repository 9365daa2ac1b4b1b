# Issue 20: CI's 3-minute chaos run (naostack-chaos --check) of the whole sim stack.
naostack_test(chaos_run_test SOURCES chaos_run_test.cpp LIBS naostack_test_support LABELS integration DOMAIN 216
              TIMEOUT 480)
add_dependencies(chaos_run_test naostack-chaos naostack naostack-node naostack-sim naostack-monitor)
