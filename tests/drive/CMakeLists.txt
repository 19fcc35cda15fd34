# drive/ suites, one folder per drive/ subfolder. World, episode and camera tests run real
# SUMO (libsumo), netconvert and OSMesa.
alvinn_add_test(drive_world_test
  SOURCES world/path_test.cpp world/scenario_test.cpp world/world_test.cpp
    world/route_planner_test.cpp world/generated_networks_test.cpp
    world/route_commands_test.cpp
  LIBS alvinn::drive alvinn::render)
# Networks users bring (issue 15): OpenStreetMap extracts the tests write, real netconvert.
alvinn_add_test(drive_world_osm_test
  SOURCES world/osm_network_test.cpp
  LIBS alvinn::drive)
# The same extracts as files, for tools/acceptance-sweep.sh (no test of its own).
add_executable(write_osm_fixtures world/write_osm_fixtures.cpp)
alvinn_target_defaults(write_osm_fixtures)
# Issue 15's acceptance, a sample: 2 km of the expert on the built-ins, generated networks
# and the OSM extracts, without an infraction (tools/acceptance-sweep.sh runs all of it).
alvinn_add_test(drive_acceptance_test
  SOURCES scenarios/acceptance_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_camera_test
  SOURCES camera/camera_source_test.cpp camera/scene_builder_test.cpp
  LIBS alvinn::drive alvinn::render)
alvinn_add_test(drive_drivers_test
  SOURCES drivers/expert_test.cpp drivers/recovery_test.cpp drivers/speed_planner_test.cpp
  LIBS alvinn::drive)
# The planner on real SUMO: a tight turn, braking before it, a red light, a priority foe.
alvinn_add_test(drive_planner_sumo_test
  SOURCES drivers/planner_sumo_test.cpp
  LIBS alvinn::drive)
# The expert re-planning after a missed turn, on the built-in town (real SUMO).
alvinn_add_test(drive_expert_replan_test
  SOURCES drivers/expert_replan_test.cpp
  LIBS alvinn::drive)
# ONNX policies through OpenCV's DNN module: the contract's errors, foreign graphs, exports.
alvinn_add_test(drive_onnx_policy_test
  SOURCES drivers/onnx_policy_test.cpp
  LIBS alvinn::drive)
# The recorder's test uses a real camera: OSMesa's and Xerces-C's own allocations are
# suppressed under LSan.
alvinn_add_test(drive_episodes_test
  SOURCES episodes/episode_recorder_test.cpp episodes/episode_runner_test.cpp
    episodes/infractions_test.cpp episodes/intervention_places_test.cpp episodes/monitor_test.cpp
    episodes/rollout_test.cpp episodes/run_episode_test.cpp episodes/vehicle_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_workers_test
  SOURCES episodes/workers_test.cpp
  LIBS alvinn::drive nlohmann_json::nlohmann_json)
alvinn_add_test(drive_dagger_test
  SOURCES dagger/dagger_config_test.cpp dagger/per_set_test.cpp dagger/run_folder_test.cpp
    dagger/training_input_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_suites_test
  SOURCES suites/suite_score_test.cpp suites/suite_test.cpp suites/survival_test.cpp
  LIBS alvinn::drive)

# The include rule between drive/'s subfolders (drive/CMakeLists.txt).
add_test(NAME DriveIncludes.OneWayBetweenSubfolders
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_drive_includes.py
          ${PROJECT_SOURCE_DIR})
