# The libFuzzer harnesses, one per reader of outside input (tests/fuzz/NAME_fuzz.cpp, seeds in
# tests/fuzz/corpus/NAME/). Read by tests/fuzz/CMakeLists.txt, tests/CMakeLists.txt and
# tools/fuzz.sh: the one list.
set(ALVINN_FUZZ_HARNESSES model_file arch scenario dagger_config suite manifest episode_file results)
