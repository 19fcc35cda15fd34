# alvinn_drive: scenarios, the SUMO world (the only libsumo user: world.cpp), vehicle
# model, expert, policies, episodes, monitor and metrics, worker processes.
set(ALVINN_SCENARIO_FILES
  oval.toml oval.nod.xml oval.edg.xml
  country.toml country.nod.xml country.edg.xml
  boulevard.toml boulevard.nod.xml boulevard.edg.xml
)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp)
list(TRANSFORM ALVINN_SCENARIO_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/
  OUTPUT_VARIABLE scenario_deps)
add_custom_command(OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/scenarios
          "-DFILES=${ALVINN_SCENARIO_FILES}" -DOUT=${embedded_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${scenario_deps} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding the built-in scenarios"
  VERBATIM)

add_library(alvinn_drive STATIC
  ${embedded_cpp}
  camera_source.cpp
  dagger.cpp
  dagger_config.cpp
  dagger_steps.cpp
  episode_recorder.cpp
  episode.cpp
  expert.cpp
  model_camera.cpp
  monitor.cpp
  net_policy.cpp
  path.cpp
  policy.cpp
  recovery.cpp
  rollout.cpp
  route_planner.cpp
  saliency.cpp
  sample_set_adapter.cpp
  scene_builder.cpp
  scenario.cpp
  stats.cpp
  subprocess.cpp
  suite.cpp
  suite_run.cpp
  suite_score.cpp
  vehicle.cpp
  workers.cpp
  world.cpp
)
add_library(alvinn::drive ALIAS alvinn_drive)
alvinn_target_defaults(alvinn_drive)
target_link_libraries(alvinn_drive
  PUBLIC alvinn::common alvinn::nets alvinn::render alvinn::datasets
  PRIVATE SUMO::libsumocpp PkgConfig::TOMLPP nlohmann_json::nlohmann_json)
