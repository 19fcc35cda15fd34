# drive/ suites. World, episode and command tests run real SUMO (libsumo) and netconvert.
alvinn_add_test(drive_unit_test
  SOURCES path_test.cpp vehicle_test.cpp expert_test.cpp monitor_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_scenario_test
  SOURCES scenario_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_world_test
  SOURCES world_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_episode_test
  SOURCES episode_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_workers_test
  SOURCES workers_test.cpp
  LIBS alvinn::drive nlohmann_json::nlohmann_json)
alvinn_add_test(drive_command_test
  SOURCES drive_command_test.cpp
  LIBS alvinn::drive nlohmann_json::nlohmann_json)
add_dependencies(drive_command_test alvinn)
alvinn_add_test(drive_dagger_test
  SOURCES dagger_config_test.cpp dagger_recovery_test.cpp
  LIBS alvinn::drive)
alvinn_add_test(drive_render_tests
  SOURCES camera_source_test.cpp scene_builder_test.cpp
  LIBS alvinn::drive alvinn::render)
# Video support: saliency maps of models, what the recorder keeps for a video (real SUMO,
# a real camera: OSMesa's and Xerces-C's own allocations are suppressed under LSan).
alvinn_add_test(drive_video_test
  SOURCES saliency_test.cpp episode_recorder_test.cpp
  LIBS alvinn::drive)
