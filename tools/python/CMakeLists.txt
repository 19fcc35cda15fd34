# The Python package `alvinn` (README "From Python"), assembled in BUILD/python/alvinn/:
# the pure-Python part (tools/python/alvinn/*.py), the pybind11 module _alvinn (it starts
# and talks to worker processes and links none of the project's libraries, which are built
# without -fPIC) and alvinn-py-worker, the worker those processes run (linked like the
# alvinn command, with its trainer).
set(ALVINN_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/alvinn)

add_executable(alvinn-py-worker
  worker_main.cpp
  env_session.cpp
  ../cmd_train.cpp
  ../cli_options.cpp
  ../scratch_dir.cpp
)
alvinn_target_defaults(alvinn-py-worker)
if(ALVINN_SANITIZE)
  # Sanitized like the tests (the Python tests run it), with their third-party suppressions.
  target_sources(alvinn-py-worker PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cpp)
endif()
target_include_directories(alvinn-py-worker PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(alvinn-py-worker PRIVATE
  alvinn::common alvinn::nets alvinn::render alvinn::datasets alvinn::drive CLI11::CLI11
  ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
set_target_properties(alvinn-py-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${ALVINN_PYTHON_PACKAGE_DIR})

pybind11_add_module(_alvinn MODULE module.cpp)
# Not alvinn_target_defaults: in an ALVINN_SANITIZE build the module must still load into an
# unsanitized /usr/bin/python3 (the workers it starts are the sanitized part).
target_compile_options(_alvinn PRIVATE -Wall -Wextra -Werror)
target_include_directories(_alvinn PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(_alvinn PRIVATE ALVINN_VERSION="${PROJECT_VERSION}")
set_target_properties(_alvinn PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ALVINN_PYTHON_PACKAGE_DIR})

set(alvinn_python_sources __init__.py _protocol.py env.py spaces.py data.py)
set(alvinn_python_outputs)
foreach(f ${alvinn_python_sources})
  add_custom_command(
    OUTPUT ${ALVINN_PYTHON_PACKAGE_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/alvinn/${f} ${ALVINN_PYTHON_PACKAGE_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/alvinn/${f}
    COMMENT "alvinn package: ${f}")
  list(APPEND alvinn_python_outputs ${ALVINN_PYTHON_PACKAGE_DIR}/${f})
endforeach()
add_custom_target(alvinn_python_package ALL DEPENDS ${alvinn_python_outputs} _alvinn alvinn-py-worker)
