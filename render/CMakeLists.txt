# alvinn_render: OSMesa context, plain Scene, rasteriser, assimp meshes, camera.
# See ../shared/DESIGN.md. Knows nothing of SUMO or learning.

# The built-in car (data/car.obj) is compiled in so it works from any working directory.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/car.obj CAR_OBJ)
configure_file(builtin_mesh.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_mesh.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/car.obj)

add_library(alvinn_render STATIC
  appearance.cpp
  camera.cpp
  camera_renderer.cpp
  context.cpp
  image_io.cpp
  mesh.cpp
  rasteriser.cpp
  tessellate.cpp
  triangulate.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_mesh.cpp
)
add_library(alvinn::render ALIAS alvinn_render)
alvinn_target_defaults(alvinn_render)
target_include_directories(alvinn_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(alvinn_render
  PUBLIC alvinn::common
  PRIVATE PkgConfig::OSMESA assimp::assimp ${OpenCV_LIBS})
