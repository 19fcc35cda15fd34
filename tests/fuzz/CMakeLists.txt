# libFuzzer harnesses for every reader of outside input, built only in the clang sub-build
# that tools/fuzz.sh makes (-DALVINN_FUZZ=ON: the libraries with -fsanitize=fuzzer-no-link
# plus ASan and UBSan, see cmake/Warnings.cmake). One executable per reader:
#   fuzz_model_file     nets/model_file.h      model files (.alv)
#   fuzz_arch           nets/arch.h            architecture descriptions
#   fuzz_scenario       drive/world/scenario.h scenario TOML and NAME[:lane=N]
#   fuzz_dagger_config  drive/dagger/dagger_config.h   DAgger experiment TOML
#   fuzz_suite          drive/suites/suite.h   benchmark suite JSON
#   fuzz_manifest       datasets/manifest.h    dataset manifests
#   fuzz_episode_file   datasets/episode_file.h  episode files through HDF5
#   fuzz_results        tools/leaderboard/results.h  benchmark results JSON
# Seed corpora live in corpus/<harness>/ (without the fuzz_ prefix).
include(${CMAKE_CURRENT_SOURCE_DIR}/harnesses.cmake)
add_custom_target(alvinn_fuzzers)
foreach(h IN LISTS ALVINN_FUZZ_HARNESSES)
  # The LeakSanitizer suppressions of the tests: third-party leaks (libhdf5's on a failed open).
  add_executable(fuzz_${h} ${h}_fuzz.cpp ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp
                 asan_options.cpp)
  alvinn_target_defaults(fuzz_${h})
  target_link_libraries(fuzz_${h} PRIVATE ${ALVINN_FUZZ_LIBS_${h}})
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  add_dependencies(alvinn_fuzzers fuzz_${h})
endforeach()
