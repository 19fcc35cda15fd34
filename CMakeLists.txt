cmake_minimum_required(VERSION 3.25)
project(alvinn VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ALVINN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Off by default: the generic code is built for baseline x86-64 and the kernels pick AVX-512,
# AVX2 or Eigen at run time (nets/isa.h), so the binary runs on any x86-64. ON compiles all
# code with -march=native: the binary then needs this machine's CPU (or a newer one).
option(ALVINN_NATIVE "Compile all code for this machine's CPU (-march=native); ties the binary to it" OFF)
option(ALVINN_TESTS "Build the GoogleTest suites" ON)
option(ALVINN_BENCH "Build the benchmarks under tools/bench" OFF)
option(ALVINN_FUZZ "Build the libFuzzer harnesses (clang only; tools/fuzz.sh makes this build)" OFF)
option(ALVINN_FUZZ_TESTS "CTest also builds the libFuzzer harnesses with clang and runs each for 5 s" OFF)
# The Python package (tools/python/): built when pybind11 and Debian's python3 headers are found.
option(ALVINN_MPI "Run dagger, collect and bench across MPI ranks (Open MPI: libopenmpi-dev); off or not found: one process" ON)
option(ALVINN_PYTHON "Build the Python package alvinn (pybind11, Debian's /usr/bin/python3)" ON)
option(ALVINN_BENCH_TORCH "Build the libtorch side-by-side benchmark (needs libtorch-dev)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Dependencies)

add_subdirectory(common)
add_subdirectory(nets)
add_subdirectory(render)
add_subdirectory(datasets)
add_subdirectory(drive)
add_subdirectory(tools)

if(ALVINN_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ALVINN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
