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

# Fuzzing (tests/fuzz/). Every build replays each harness's seed corpus, which holds the
# crash input of every past finding, through the harness with this build's own compiler
# (FuzzCorpus.*: a second or less each, sanitized in an ALVINN_SANITIZE build), so that no
# finding comes back. Searching for new inputs needs clang's libFuzzer and a second build of
# the libraries with clang, ASan and UBSan: tools/fuzz.sh does it, and with ALVINN_FUZZ_TESTS=ON
# (tools/test.sh sets it) CTest does too: Fuzz.Build, then a short run of each harness, Fuzz.*.
include(${PROJECT_SOURCE_DIR}/tests/fuzz/harnesses.cmake)
foreach(h IN LISTS ALVINN_FUZZ_HARNESSES)
  add_executable(fuzz_replay_${h} ${PROJECT_SOURCE_DIR}/tests/fuzz/${h}_fuzz.cpp
                 ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
  if(ALVINN_SANITIZE)
    target_sources(fuzz_replay_${h} PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp
                   ${PROJECT_SOURCE_DIR}/tests/fuzz/asan_options.cpp)
  endif()
  alvinn_target_defaults(fuzz_replay_${h})
  target_link_libraries(fuzz_replay_${h} PRIVATE ${ALVINN_FUZZ_LIBS_${h}})
  add_test(NAME FuzzCorpus.${h}
           COMMAND fuzz_replay_${h} ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${h})
  set_tests_properties(FuzzCorpus.${h} PROPERTIES ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
endforeach()

if(ALVINN_FUZZ_TESTS)
  find_program(ALVINN_CLANGXX clang++)
  if(ALVINN_CLANGXX)
    execute_process(COMMAND ${ALVINN_CLANGXX} -print-resource-dir OUTPUT_VARIABLE clang_resources
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  if(NOT ALVINN_CLANGXX OR NOT EXISTS "${clang_resources}/lib/linux/libclang_rt.fuzzer-x86_64.a")
    message(FATAL_ERROR "ALVINN_FUZZ_TESTS needs clang++ and libFuzzer (tools/install-deps.sh)")
  endif()
  set(fuzz_env "ALVINN_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
  add_test(NAME Fuzz.Build COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh build)
  # COST: CTest starts the long clang build first, beside the other tests, instead of last.
  set_tests_properties(Fuzz.Build PROPERTIES
    FIXTURES_SETUP alvinn_fuzz ENVIRONMENT "${fuzz_env}" TIMEOUT 3600 COST 10000)
  # Short and deterministic: a fixed seed, from the seed corpus alone, on the portable backend
  # whatever the CPU, so at most `runs` inputs that are the same on every machine (all tried
  # before they went in) or 20 s. The episode-file harness is slow (~130 inputs/s: an HDF5
  # file per input) and gets fewer.
  foreach(h IN LISTS ALVINN_FUZZ_HARNESSES)
    set(runs 20000)
    if(h STREQUAL "episode_file")
      set(runs 400)
    endif()
    add_test(NAME Fuzz.${h}
             COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh ${h} 20 -seed=1 -runs=${runs})
    set_tests_properties(Fuzz.${h} PROPERTIES FIXTURES_REQUIRED alvinn_fuzz
                         ENVIRONMENT "${fuzz_env};ALVINN_FUZZ_FRESH=1;ALVINN_ISA=eigen")
  endforeach()
endif()

add_subdirectory(common)
add_subdirectory(nets)
add_subdirectory(render)
add_subdirectory(datasets)
add_subdirectory(drive)
add_subdirectory(tools)
if(ALVINN_PYTHON_FOUND)
  add_subdirectory(python)
endif()
