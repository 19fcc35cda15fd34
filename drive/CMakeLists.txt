# alvinn_drive: the glue between SUMO, the camera and the networks, one subfolder per job.
# A subfolder may include itself and the folders listed before it, never one listed after
# (tools/check_drive_includes.py checks it; a CTest test runs it):
#
#   world/     one SUMO simulation (world.cpp and signals.cpp use libsumo), road geometry and
#              its graph, routes and their centre lines, scenarios, building networks
#              (netconvert, netgenerate). Includes nothing else of drive/.
#   camera/    what the sensors give (Observation, Frame, FrameSource), the scene built from
#              the world for the renderer, the camera a model needs. May include world/.
#   drivers/   what drives: the Policy interface, the scripted expert, a network, DAgger's
#              beta-mixture, recovery views' poses and labels. May include world/, camera/.
#   episodes/  running episodes: the step-by-step runner and its hooks, the ego's dynamics,
#              the monitor and metrics, recording into datasets, one factory that builds an
#              episode, worker processes, recording dataset folders. May include the above.
#   dagger/    the DAgger experiment: its config, run folder, train and evaluate steps.
#              May include world/ … episodes/.
#   suites/    versioned benchmark suites: definitions, running, scoring. May include
#              world/ … episodes/ (not dagger/).
set(ALVINN_SCENARIO_FILES
  oval.toml oval.nod.xml oval.edg.xml
  country.toml country.nod.xml country.edg.xml
  boulevard.toml boulevard.nod.xml boulevard.edg.xml
  town.toml town.nod.xml town.edg.xml
)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp)
list(TRANSFORM ALVINN_SCENARIO_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/
  OUTPUT_VARIABLE scenario_deps)
add_custom_command(OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/scenarios
          "-DFILES=${ALVINN_SCENARIO_FILES}" -DOUT=${embedded_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/world/embed_files.cmake
  DEPENDS ${scenario_deps} ${CMAKE_CURRENT_SOURCE_DIR}/world/embed_files.cmake
  COMMENT "Embedding the built-in scenarios"
  VERBATIM)

add_library(alvinn_drive STATIC
  ${embedded_cpp}
  world/path.cpp
  world/route_planner.cpp
  world/route_path.cpp
  world/generated_networks.cpp
  world/route_lanes.cpp
  world/route_commands.cpp
  world/signals.cpp
  world/network_build.cpp
  world/network_summary.cpp
  world/scenario.cpp
  world/subprocess.cpp
  world/toml_keys.cpp
  world/world.cpp
  camera/camera_source.cpp
  camera/model_camera.cpp
  camera/scene_builder.cpp
  drivers/curvature_profile.cpp
  drivers/expert.cpp
  drivers/lane_change_gap.cpp
  drivers/model_policy.cpp
  drivers/net_policy.cpp
  drivers/onnx_policy.cpp
  drivers/policy.cpp
  drivers/recovery.cpp
  drivers/speed_planner.cpp
  episodes/episode_factory.cpp
  episodes/episode_recorder.cpp
  episodes/episode_runner.cpp
  episodes/monitor.cpp
  episodes/ranked_workers.cpp
  episodes/rollout.cpp
  episodes/run_episode.cpp
  episodes/stats.cpp
  episodes/vehicle.cpp
  episodes/workers.cpp
  dagger/dagger.cpp
  dagger/dagger_config.cpp
  dagger/dagger_steps.cpp
  dagger/run_folder.cpp
  dagger/training_input.cpp
  suites/suite.cpp
  suites/suite_run.cpp
  suites/suite_score.cpp
  suites/survival.cpp
  suites/suite_bootstrap.cpp
)
add_library(alvinn::drive ALIAS alvinn_drive)
alvinn_target_defaults(alvinn_drive)
target_link_libraries(alvinn_drive
  PUBLIC alvinn::common alvinn::nets alvinn::render alvinn::datasets
  PRIVATE SUMO::libsumocpp PkgConfig::TOMLPP nlohmann_json::nlohmann_json opencv_dnn opencv_core)
