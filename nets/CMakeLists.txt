# alvinn_nets: tensors, the im2col/GEMM core, layers, losses, optimisers, steering bins,
# model files and training. Depends on Eigen only.
add_library(alvinn_nets STATIC
  gemm.cpp
)
add_library(alvinn::nets ALIAS alvinn_nets)
alvinn_target_defaults(alvinn_nets)
target_link_libraries(alvinn_nets PUBLIC alvinn::common PRIVATE Eigen3::Eigen Threads::Threads)
