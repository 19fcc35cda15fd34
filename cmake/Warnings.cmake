# Compile options for the project's own targets: call alvinn_target_defaults(target).
# Third-party headers are included as SYSTEM by their imported targets, so -Werror
# applies to our code only.
add_library(alvinn_options INTERFACE)
target_compile_options(alvinn_options INTERFACE -Wall -Wextra)
# Warnings are errors in every build but the fuzzing one: that one is clang's, whose extra
# warnings about code GCC builds cleanly must not stop the harnesses.
if(NOT ALVINN_FUZZ)
  target_compile_options(alvinn_options INTERFACE -Werror)
endif()
if(ALVINN_NATIVE)
  target_compile_options(alvinn_options INTERFACE -march=native)
endif()
# GCC 12's own avx512fintrin.h self-initialises (`__m512 __Y = __Y;`) and trips
# -Wmaybe-uninitialized once its AVX-512 intrinsics inline (GCC bug 105593): in the AVX-512
# backend's sources (nets/avx512/), and in any code built with an AVX-512 -march.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(alvinn_options INTERFACE -Wno-maybe-uninitialized)
endif()
if(ALVINN_SANITIZE)
  target_compile_options(alvinn_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(alvinn_options INTERFACE -fsanitize=address,undefined)
endif()

if(ALVINN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ALVINN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library; the harnesses link -fsanitize=fuzzer.
  target_compile_options(alvinn_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

function(alvinn_target_defaults target)
  target_link_libraries(${target} PRIVATE alvinn_options)
endfunction()
