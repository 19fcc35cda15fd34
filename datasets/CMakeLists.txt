# alvinn_datasets: see ../shared/DESIGN.md for what this folder owns.
add_library(alvinn_datasets INTERFACE)
add_library(alvinn::datasets ALIAS alvinn_datasets)
target_link_libraries(alvinn_datasets INTERFACE alvinn::common)
