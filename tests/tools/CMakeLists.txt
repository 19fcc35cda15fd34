# tools/: the command line's libraries and end-to-end runs of `alvinn` subcommands.
# One alvinn_add_test per area; append new suites below.

# Bench: suite definitions, scoring, and `alvinn bench` end to end (real SUMO, OSMesa).
alvinn_add_test(bench_tests
  SOURCES
    bench_suite_test.cpp
    bench_score_test.cpp
    bench_run_test.cpp
  LIBS alvinn::leaderboard alvinn::drive alvinn::nets)
add_dependencies(bench_tests alvinn)

# Leaderboard: results files, validation, ranking, Markdown, the HTML page in real
# headless Chromium, and `alvinn leaderboard` end to end.
alvinn_add_test(leaderboard_tests
  SOURCES
    leaderboard_results_test.cpp
    leaderboard_page_test.cpp
  LIBS alvinn::leaderboard alvinn::drive)
add_dependencies(leaderboard_tests alvinn)

# DAgger: `alvinn dagger` (kill -9 / resume), `alvinn collect`, `alvinn train --data`.
alvinn_add_test(dagger_command_tests
  SOURCES dagger_command_test.cpp
  LIBS alvinn::datasets)
add_dependencies(dagger_command_tests alvinn)

# Video: `alvinn video --saliency` and `alvinn drive --video` (real SUMO, OSMesa, ffprobe).
alvinn_add_test(video_command_tests
  SOURCES video_command_test.cpp
  LIBS alvinn::datasets alvinn::nets nlohmann_json::nlohmann_json)
add_dependencies(video_command_tests alvinn)
