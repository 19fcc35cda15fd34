# GoogleTest suites, one folder per source folder (tests/<folder>/<file>_test.cpp).
# alvinn_add_test(NAME SOURCES... LIBS...) builds one executable and registers each
# of its tests with CTest (discovered when ctest runs, so sanitizer builds stay cheap).
function(alvinn_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(ALVINN_SANITIZE)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp)
  endif()
  alvinn_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ALVINN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ALVINN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Listing a sanitizer build's tests on a loaded 2-core machine took more than CMake's
  # default 5 s (the ASan run then failed before any test ran).
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LP_NUM_THREADS=0")
endfunction()

add_subdirectory(common)
add_subdirectory(nets)
add_subdirectory(render)
add_subdirectory(datasets)
add_subdirectory(drive)
add_subdirectory(tools)
