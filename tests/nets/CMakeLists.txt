alvinn_add_test(nets_test
  SOURCES
    activations_test.cpp
    conv2d_test.cpp
    dense_test.cpp
    im2col_test.cpp
  LIBS alvinn::nets)
