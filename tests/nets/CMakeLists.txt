alvinn_add_test(nets_gemm_test SOURCES gemm_test.cpp LIBS alvinn::nets)
alvinn_add_test(nets_test
  SOURCES
    acting_test.cpp
    activations_test.cpp
    arch_test.cpp
    bins_test.cpp
    conv2d_test.cpp
    conv_direct_test.cpp
    dense_test.cpp
    im2col_pack_test.cpp
    im2col_test.cpp
    input_normalisation_test.cpp
    isa_test.cpp
    losses_test.cpp
    model_file_test.cpp
    network_test.cpp
    optimizer_test.cpp
    synthetic_road_test.cpp
    trainer_test.cpp
    transpose_test.cpp
  LIBS alvinn::nets)
