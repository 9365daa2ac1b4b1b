naostack_test(runtime_unit_test SOURCES params_test.cpp reflect_test.cpp param_table_test.cpp
              LIBS naostack_runtime naostack_test_support LABELS unit)
