# tools/: the command line's libraries and end-to-end runs of `alvinn` subcommands.
# One alvinn_add_test per area; append new suites below.

# `alvinn bench` end to end (real SUMO, OSMesa): the driving suite and its results file.
alvinn_add_test(bench_command_tests
  SOURCES bench_command_test.cpp
  LIBS alvinn::leaderboard alvinn::drive alvinn::nets)
add_dependencies(bench_command_tests alvinn)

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

# `alvinn drive` end to end: stats, trajectories, workers that die, --net.
alvinn_add_test(drive_command_tests
  SOURCES drive_command_test.cpp
  LIBS alvinn::drive nlohmann_json::nlohmann_json)
add_dependencies(drive_command_tests alvinn)

# Saliency maps of models (forward passes only).
alvinn_add_test(saliency_tests
  SOURCES saliency_test.cpp
  LIBS alvinn::saliency)

# Video: `alvinn video --saliency` and `alvinn drive --video` (real SUMO, OSMesa, ffprobe).
alvinn_add_test(video_command_tests
  SOURCES video_command_test.cpp
  LIBS alvinn::datasets alvinn::nets nlohmann_json::nlohmann_json)
add_dependencies(video_command_tests alvinn)

# Every writer's temporary naming and the one clean-up (each command stopped just before its
# rename and killed there: real processes and signals), and every output refusing to replace
# a file of another kind.
alvinn_add_test(temporaries_tests
  SOURCES temporaries_test.cpp outputs_test.cpp
  LIBS alvinn::datasets)
add_dependencies(temporaries_tests alvinn)

# `alvinn net` and --osm end to end: OpenStreetMap extracts the test writes, real netconvert.
alvinn_add_test(net_command_tests
  SOURCES net_command_test.cpp
  LIBS alvinn::drive)
add_dependencies(net_command_tests alvinn)

# The ego's route from the command line (--route, --from/--to), the town and the generated
# scenarios in `alvinn scenarios`, `alvinn render --net` (real SUMO, netgenerate, OSMesa).
alvinn_add_test(route_options_tests
  SOURCES route_options_test.cpp
  LIBS alvinn::drive nlohmann_json::nlohmann_json)
add_dependencies(route_options_tests alvinn)

# ONNX: `alvinn export --onnx`, and `drive`/`bench --policy MODEL.onnx` driving exactly like the
# model's .alv (real SUMO, OSMesa, OpenCV's DNN module).
alvinn_add_test(export_command_tests
  SOURCES export_command_test.cpp
  LIBS alvinn::drive alvinn::nets nlohmann_json::nlohmann_json)
add_dependencies(export_command_tests alvinn)

# `alvinn dataset export`: a collected dataset (real SUMO, OSMesa) in the Minari layout, read
# back with h5py; bad sources and foreign output folders.
alvinn_add_test(dataset_command_tests
  SOURCES dataset_command_test.cpp
  LIBS alvinn::datasets)
add_dependencies(dataset_command_tests alvinn)

# A DAgger run's report: gnuplot's charts (PNG and SVG), report.html in headless Chromium.
alvinn_add_test(report_tests
  SOURCES report_test.cpp
  LIBS alvinn::report alvinn::leaderboard alvinn::drive ${OpenCV_LIBS})

# MPI (issue 18): `mpirun -np 2|3 alvinn dagger|bench` against the single process, a failing
# rank and --resume (real Open MPI ranks on this host). Labelled mpi; ~2-4 min on 2 cores.
if(ALVINN_MPI_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(mpi_command_tests mpi_command_test.cpp)
  alvinn_target_defaults(mpi_command_tests)
  target_link_libraries(mpi_command_tests PRIVATE alvinn::datasets nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(mpi_command_tests PRIVATE ALVINN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ALVINN_BINARY_DIR="${PROJECT_BINARY_DIR}" ALVINN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  if(ALVINN_SANITIZE)
    target_sources(mpi_command_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp)
  endif()
  gtest_discover_tests(mpi_command_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LP_NUM_THREADS=0" LABELS mpi TIMEOUT 900)
  add_dependencies(mpi_command_tests alvinn)
endif()
