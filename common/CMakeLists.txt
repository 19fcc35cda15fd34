# alvinn_common: what every module may use, on the standard library alone: errors and the
# invariant check, the one problem collector, text files and atomic writes (one temporary
# naming, one stale-file clean-up), the one hash, shortest round-trip numbers, config-key
# tables, and the default steering-bin layout.
add_library(alvinn_common STATIC
  config_keys.cpp
  hash.cpp
  number_text.cpp
  problems.cpp
  steering_bins.cpp
  text_file.cpp
)
add_library(alvinn::common ALIAS alvinn_common)
alvinn_target_defaults(alvinn_common)
target_include_directories(alvinn_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(alvinn_common PUBLIC ALVINN_VERSION="${PROJECT_VERSION}")
