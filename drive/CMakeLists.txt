# alvinn_drive: see ../shared/DESIGN.md for what this folder owns.
add_library(alvinn_drive INTERFACE)
add_library(alvinn::drive ALIAS alvinn_drive)
target_link_libraries(alvinn_drive INTERFACE alvinn::common)
