# drive/ suites. World, episode and command tests run real SUMO (libsumo) and netconvert.
alvinn_add_test(drive_render_tests
  SOURCES camera_source_test.cpp scene_builder_test.cpp
  LIBS alvinn::drive alvinn::render)
