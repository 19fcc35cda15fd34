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
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LP_NUM_THREADS=0")
endfunction()

# Fuzzing (tests/fuzz/, tools/fuzz.sh), when clang and its libFuzzer runtime are installed: a
# clang build of the harnesses in its own folder (fuzz/ here), then each harness for a few
# seconds from its seed corpus — which replays every crash input of past findings too.
find_program(ALVINN_CLANGXX clang++)
if(ALVINN_CLANGXX)
  execute_process(COMMAND ${ALVINN_CLANGXX} -print-resource-dir OUTPUT_VARIABLE clang_resources
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
if(ALVINN_CLANGXX AND EXISTS "${clang_resources}/lib/linux/libclang_rt.fuzzer-x86_64.a")
  include(${PROJECT_SOURCE_DIR}/tests/fuzz/harnesses.cmake)
  set(fuzz_env "ALVINN_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
  add_test(NAME Fuzz.Build COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh build)
  set_tests_properties(Fuzz.Build PROPERTIES
    FIXTURES_SETUP alvinn_fuzz ENVIRONMENT "${fuzz_env}" TIMEOUT 3600)
  foreach(h IN LISTS ALVINN_FUZZ_HARNESSES)
    add_test(NAME Fuzz.${h} COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh ${h} 5)
    set_tests_properties(Fuzz.${h} PROPERTIES FIXTURES_REQUIRED alvinn_fuzz ENVIRONMENT "${fuzz_env}")
  endforeach()
else()
  message(STATUS "clang++ with libFuzzer not found: the fuzz tests are skipped (tools/install-deps.sh)")
endif()

add_subdirectory(common)
add_subdirectory(nets)
add_subdirectory(render)
add_subdirectory(datasets)
add_subdirectory(drive)
add_subdirectory(tools)
