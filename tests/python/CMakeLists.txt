# The Python package's tests (pytest, Debian's /usr/bin/python3), one CTest test per file so
# that `ctest -j2` runs them side by side. They import the package from BUILD/python and run
# this build's alvinn command for the command line's side of each comparison. Nothing is
# written into the source tree (no .pytest_cache, no __pycache__).
foreach(t env data examples)
  add_test(NAME Python.${t}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(Python.${t} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;ALVINN_BINARY=$<TARGET_FILE:alvinn>;SUMO_HOME=/usr/share/sumo;LP_NUM_THREADS=0"
    TIMEOUT 600 COST 200)
endforeach()
