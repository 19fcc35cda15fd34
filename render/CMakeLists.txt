# alvinn_render: see ../shared/DESIGN.md for what this folder owns.
add_library(alvinn_render INTERFACE)
add_library(alvinn::render ALIAS alvinn_render)
target_link_libraries(alvinn_render INTERFACE alvinn::common)
