# common/: errors, problems, text files and atomic writes (a writer killed mid-write),
# hashes, numbers as text, config-key tables, names from files, output folders staged whole.
alvinn_add_test(common_test
  SOURCES config_keys_test.cpp error_test.cpp file_lock_test.cpp hash_test.cpp names_test.cpp
    problems_test.cpp
    output_files_test.cpp text_file_test.cpp
  LIBS alvinn::common)
