# The libFuzzer harnesses, one per reader of outside input (tests/fuzz/NAME_fuzz.cpp, seeds in
# tests/fuzz/corpus/NAME/), and the libraries each one links. Read by tests/fuzz/CMakeLists.txt
# (the clang fuzz build), tests/CMakeLists.txt (the corpus replays) and tools/fuzz.sh: the one
# list.
set(ALVINN_FUZZ_HARNESSES model_file arch scenario dagger_config suite manifest episode_file results onnx_info)
set(ALVINN_FUZZ_LIBS_model_file alvinn::nets)
set(ALVINN_FUZZ_LIBS_arch alvinn::nets)
set(ALVINN_FUZZ_LIBS_scenario alvinn::drive)
set(ALVINN_FUZZ_LIBS_dagger_config alvinn::drive)
set(ALVINN_FUZZ_LIBS_suite alvinn::drive)
set(ALVINN_FUZZ_LIBS_manifest alvinn::datasets)
set(ALVINN_FUZZ_LIBS_episode_file alvinn::datasets)
set(ALVINN_FUZZ_LIBS_results alvinn::leaderboard alvinn::drive)
set(ALVINN_FUZZ_LIBS_onnx_info alvinn::drive)
