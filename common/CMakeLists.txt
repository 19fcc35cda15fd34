# alvinn_common: what every module may use, on the standard library alone: errors and the
# invariant check, the one rule for names that come from files, the one problem collector,
# text files and atomic writes (one temporary naming, one stale-file clean-up, lock files that
# own temporaries and dataset folders), outputs
# claimed before any work, the one hash, shortest round-trip numbers, config-key tables, and
# the default steering-bin layout.
add_library(alvinn_common STATIC
  config_keys.cpp
  hash.cpp
  names.cpp
  number_text.cpp
  output_files.cpp
  problems.cpp
  ranks.cpp
  steering_bins.cpp
  file_lock.cpp
  text_file.cpp
)
add_library(alvinn::common ALIAS alvinn_common)
alvinn_target_defaults(alvinn_common)
target_include_directories(alvinn_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(alvinn_common PUBLIC ALVINN_VERSION="${PROJECT_VERSION}")
