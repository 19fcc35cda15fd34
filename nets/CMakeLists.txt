# alvinn_nets: tensors, the im2col/GEMM core and its kernel backends, layers, losses,
# optimisers, steering bins, model files and training. Depends on Eigen only.
#
# Kernel backends (nets/isa.h): the generic code is compiled with the project's flags
# (baseline x86-64 unless ALVINN_NATIVE); each x86 backend's sources with exactly the flags
# of its x86-64 level on top, and the process picks the best backend its CPU runs. So one
# binary runs on any x86-64 and still uses AVX-512 where there is AVX-512. Backend sources
# must not share inline code with generic code (nets/backend.h says why and how);
# tools/check-isa-leaks.sh checks the linked binary.
add_library(alvinn_nets STATIC
  acting.cpp
  activations.cpp
  arch.cpp
  backends.cpp
  bins.cpp
  compute.cpp
  conv2d.cpp
  conv_direct.cpp
  data_parallel.cpp
  conditioning.cpp
  dense.cpp
  eigen/product.cpp
  gemm.cpp
  im2col.cpp
  im2col_pack.cpp
  input_normalisation.cpp
  isa.cpp
  losses.cpp
  model.cpp
  model_file.cpp
  network.cpp
  onnx/onnx_export.cpp
  onnx/onnx_info.cpp
  onnx/protobuf.cpp
  optimizer.cpp
  synthetic_road.cpp
  tensor.cpp
  thread_pool.cpp
  trainer.cpp
  training_set.cpp
  transpose.cpp
)
add_library(alvinn::nets ALIAS alvinn_nets)
alvinn_target_defaults(alvinn_nets)
target_link_libraries(alvinn_nets PUBLIC alvinn::common PRIVATE Eigen3::Eigen Threads::Threads)
# Adam's square root: without errno GCC vectorises the update loop (a scalar sqrtss with an
# errno branch per parameter was 4 % of a CNN training step). Nothing in nets reads errno.
set_source_files_properties(optimizer.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(avx2_sources
    avx2/conv_direct.cpp
    avx2/gemm_direct.cpp
    avx2/gemm_kernel.cpp
    avx2/im2col.cpp
    avx2/transpose.cpp
  )
  set(avx512_sources
    avx512/conv_direct.cpp
    avx512/conv_passes.cpp
    avx512/gemm_direct.cpp
    avx512/gemm_kernel.cpp
    avx512/im2col.cpp
    avx512/im2col_pack.cpp
    avx512/transpose.cpp
  )
  target_sources(alvinn_nets PRIVATE ${avx2_sources} ${avx512_sources})
  target_compile_definitions(alvinn_nets PRIVATE ALVINN_X86_BACKENDS)
  # Flags added to whatever the project compiles with (so -march=native or a CMAKE_CXX_FLAGS
  # -march keeps its tuning): exactly the sets isa.cpp checks the CPU for.
  # x86-64-v3: AVX, AVX2, BMI1, BMI2, F16C, FMA, LZCNT, MOVBE (and v2's SSE4.2, POPCNT); the
  # AVX2 backend never gets AVX-512 instructions, even when the project's flags allow them.
  set(x86_64_v3 -mavx2 -mfma -mbmi -mbmi2 -mf16c -mlzcnt -mmovbe -mpopcnt -msse4.2)
  # x86-64-v4: v3 + AVX-512 F, BW, CD, DQ, VL.
  set(avx512_options "${x86_64_v3};-mavx512f;-mavx512bw;-mavx512cd;-mavx512dq;-mavx512vl")
  set(avx2_options "${x86_64_v3};-mno-avx512f")
  if(ALVINN_FUZZ)
    # The fuzz build (clang) instruments the readers of outside input; the kernels read none,
    # and ASan made clang take 150 s for each of two AVX-512 files (4 s without: 280 of the
    # build's 700 s of compile jobs). This also drops their coverage counters, so which
    # backend the CPU runs does not steer the fuzzer. The GCC sanitizer build of the tests
    # covers them.
    list(APPEND avx2_options -fno-sanitize=all)
    list(APPEND avx512_options -fno-sanitize=all)
  endif()
  set_source_files_properties(${avx2_sources} PROPERTIES COMPILE_OPTIONS "${avx2_options}")
  set_source_files_properties(${avx512_sources} PROPERTIES COMPILE_OPTIONS "${avx512_options}")
endif()
