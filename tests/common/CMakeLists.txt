alvinn_add_test(common_test SOURCES error_test.cpp LIBS alvinn::common)
