alvinn_add_test(render_tests
  SOURCES
    appearance_test.cpp
    camera_renderer_test.cpp
    camera_test.cpp
    context_test.cpp
    golden_test.cpp
    mesh_test.cpp
    tessellate_test.cpp
    triangulate_test.cpp
  LIBS alvinn::render ${OpenCV_LIBS} Threads::Threads)
