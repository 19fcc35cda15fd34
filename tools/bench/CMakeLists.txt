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

add_executable(alvinn_nets_bench nets_bench.cpp)
alvinn_target_defaults(alvinn_nets_bench)
target_link_libraries(alvinn_nets_bench PRIVATE alvinn::nets benchmark::benchmark)

add_executable(alvinn_video_bench video_bench.cpp)
alvinn_target_defaults(alvinn_video_bench)
target_link_libraries(alvinn_video_bench PRIVATE alvinn::datasets)

add_executable(alvinn_scaling_probe scaling_probe.cpp)
alvinn_target_defaults(alvinn_scaling_probe)

add_executable(alvinn_drive_bench drive_bench.cpp)
alvinn_target_defaults(alvinn_drive_bench)
target_link_libraries(alvinn_drive_bench PRIVATE alvinn::drive)

# libtorch side by side (ALVINN_BENCH_TORCH): Debian's libtorch-dev ships TorchConfig.cmake
# under /usr/lib/x86_64-linux-gnu/cmake/Torch, found on the default prefix path.
if(ALVINN_BENCH_TORCH)
  find_package(Torch REQUIRED)
  add_executable(alvinn_torch_bench torch_bench.cpp)
  alvinn_target_defaults(alvinn_torch_bench)
  target_link_libraries(alvinn_torch_bench PRIVATE alvinn::nets benchmark::benchmark ${TORCH_LIBRARIES})
endif()
