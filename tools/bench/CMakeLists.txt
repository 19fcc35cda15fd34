# Benchmarks (ALVINN_BENCH=ON): Google Benchmark executables, never run as tests.
# OpenBLAS and libtorch are peers to compare against and are linked here only.
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)   # PkgConfig::OPENBLAS

add_executable(alvinn_gemm_bench gemm_bench.cpp)
alvinn_target_defaults(alvinn_gemm_bench)
target_link_libraries(alvinn_gemm_bench PRIVATE
  alvinn::nets benchmark::benchmark PkgConfig::OPENBLAS Eigen3::Eigen)

add_executable(alvinn_render_bench render_bench.cpp)
alvinn_target_defaults(alvinn_render_bench)
target_link_libraries(alvinn_render_bench PRIVATE alvinn::drive alvinn::render)

add_executable(alvinn_video_bench video_bench.cpp)
alvinn_target_defaults(alvinn_video_bench)
target_link_libraries(alvinn_video_bench PRIVATE alvinn::datasets)
