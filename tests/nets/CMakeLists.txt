alvinn_add_test(nets_gemm_test SOURCES gemm_test.cpp LIBS alvinn::nets)
alvinn_add_test(nets_test
  SOURCES
    acting_test.cpp
    activations_test.cpp
    arch_test.cpp
    bins_test.cpp
    conditioning_test.cpp
    conv2d_test.cpp
    conv_direct_test.cpp
    data_parallel_test.cpp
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
    trainer_ranks_test.cpp
    transpose_test.cpp
  LIBS alvinn::nets)

# One binary for every x86-64 (nets/isa.h), checked where the generic code targets baseline
# x86-64 (not with ALVINN_NATIVE or an -march of CMAKE_CXX_FLAGS, which tie the binary to a
# CPU): no backend code can reach generic code (tools/check-isa-leaks.sh; its object check
# holds for every build), and under qemu-user the binary runs on an AVX2-only and a pre-AVX
# CPU with their backends.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(leak_check ${PROJECT_SOURCE_DIR}/tools/check-isa-leaks.sh
    ${PROJECT_BINARY_DIR}/nets/CMakeFiles/alvinn_nets.dir)
  if(NOT ALVINN_NATIVE AND NOT CMAKE_CXX_FLAGS MATCHES "-march|-mavx")
    list(APPEND leak_check $<TARGET_FILE:alvinn>)
    # Sanitizer runtimes do not run under qemu-user.
    if(NOT ALVINN_SANITIZE)
      alvinn_add_test(nets_isa_cpu_test SOURCES isa_cpu_test.cpp LIBS)
      add_dependencies(nets_isa_cpu_test alvinn nets_test)
    endif()
  endif()
  add_test(NAME nets_isa_leaks COMMAND ${leak_check})
endif()

# ONNX out (nets/onnx/): the exported graphs run by OpenCV's DNN module against alvinn's
# forward, and checked by Debian's python3-onnx (skipped with a message when it is missing).
alvinn_add_test(nets_onnx_test SOURCES onnx_export_test.cpp LIBS alvinn::nets opencv_dnn opencv_core)
