# alvinn_nets: tensors, the im2col/GEMM core, layers, losses, optimisers, steering bins,
# model files and training. Depends on Eigen only.
add_library(alvinn_nets STATIC
  activations.cpp
  arch.cpp
  conv2d.cpp
  dense.cpp
  gemm.cpp
  im2col.cpp
  network.cpp
  tensor.cpp
)
add_library(alvinn::nets ALIAS alvinn_nets)
alvinn_target_defaults(alvinn_nets)
target_link_libraries(alvinn_nets PUBLIC alvinn::common PRIVATE Eigen3::Eigen Threads::Threads)
