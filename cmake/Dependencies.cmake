# Every third-party dependency is found here, once. All come from Debian packages
# (tools/install-deps.sh); nothing is downloaded at configure, build or run time.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)                 # Eigen3::Eigen
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)   # PkgConfig::OSMESA (never libGL)
find_package(assimp REQUIRED)                               # assimp::assimp
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)  # dnn: ONNX policies (drive/drivers/onnx_policy.cpp)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)  # PkgConfig::FFMPEG (datasets/h264_writer.cpp only)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SUMO CONFIG REQUIRED)                          # no version: Debian ships no version file
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
if(ALVINN_TESTS)
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
endif()
if(ALVINN_BENCH)
  find_package(benchmark REQUIRED)
endif()

# MPI (issue 18): only tools/mpi/mpi_session.cpp includes mpi.h. Missing: one process only, and
# a launch by mpirun is refused with a clear message (tools/mpi/mpi_session_none.cpp).
set(ALVINN_MPI_FOUND OFF)
if(ALVINN_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(ALVINN_MPI_FOUND ON)
  else()
    message(STATUS "alvinn: no MPI (needs libopenmpi-dev and openmpi-bin: tools/install-deps.sh)")
  endif()
endif()

# The Python package: Debian's interpreter (the python3 first on PATH may be another build
# that sees none of Debian's modules) and its pybind11-dev. Missing: the package is skipped.
set(ALVINN_PYTHON_FOUND OFF)
if(ALVINN_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(ALVINN_PYTHON_FOUND ON)
  else()
    message(STATUS "alvinn: no Python package (needs python3-dev and pybind11-dev: tools/install-deps.sh)")
  endif()
endif()
