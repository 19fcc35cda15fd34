# alvinn_nets: tensors, the im2col/GEMM core, layers, losses, optimisers, steering bins,
# model files and training. Depends on Eigen only.
add_library(alvinn_nets STATIC
  acting.cpp
  activations.cpp
  arch.cpp
  bins.cpp
  conv2d.cpp
  conv_direct.cpp
  dense.cpp
  gemm.cpp
  gemm_direct.cpp
  gemm_kernel.cpp
  gemm_threads.cpp
  im2col.cpp
  im2col_pack.cpp
  input_normalisation.cpp
  losses.cpp
  model.cpp
  model_file.cpp
  network.cpp
  optimizer.cpp
  synthetic_road.cpp
  tensor.cpp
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
