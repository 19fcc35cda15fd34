# Header-only pieces every library shares: the error type and the invariant check.
add_library(alvinn_common INTERFACE)
add_library(alvinn::common ALIAS alvinn_common)
target_include_directories(alvinn_common INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(alvinn_common INTERFACE ALVINN_VERSION="${PROJECT_VERSION}")
