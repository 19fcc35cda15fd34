add_subdirectory(leaderboard)
add_subdirectory(saliency)
add_subdirectory(report)
# The alvinn command line: one executable, one file per subcommand (cmd_<name>.cpp).
add_executable(alvinn
  main.cpp
  cli_options.cpp
  cmd_video.cpp
  cmd_dataset.cpp
  cmd_drive.cpp
  cmd_net.cpp
  cmd_render.cpp
  cmd_scenarios.cpp
  cmd_train.cpp
  cmd_bench.cpp
  cmd_leaderboard.cpp
  cmd_collect.cpp
  cmd_dagger.cpp
  cmd_export.cpp
  scratch_dir.cpp
  mpi/rank_folders.cpp
)
alvinn_target_defaults(alvinn)
# The MPI layer: Open MPI when found (ALVINN_MPI), else the one-process stand-in that refuses
# a launch by mpirun with a clear message.
if(ALVINN_MPI_FOUND)
  target_sources(alvinn PRIVATE mpi/mpi_session.cpp)
  target_link_libraries(alvinn PRIVATE MPI::MPI_C)
else()
  target_sources(alvinn PRIVATE mpi/mpi_session_none.cpp)
endif()
# A sanitized alvinn loads SUMO networks in-process too (`alvinn net`, `render`): what Xerces-C
# and Mesa keep at exit is theirs (tests/lsan_suppressions.cpp), as in the tests.
if(ALVINN_SANITIZE)
  target_sources(alvinn PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp)
endif()
target_link_libraries(alvinn PRIVATE
  alvinn::common alvinn::nets alvinn::render alvinn::datasets alvinn::drive alvinn::leaderboard alvinn::saliency alvinn::report
  CLI11::CLI11)

if(ALVINN_PYTHON_FOUND)
  add_subdirectory(python)
endif()

if(ALVINN_BENCH)
  add_subdirectory(bench)
endif()
