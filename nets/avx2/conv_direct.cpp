// The AVX2 direct convolution forward (nets/conv_direct.h): nets/direct_forward.h at 8 lanes
// and 16 registers (smaller tiles than AVX-512's). This backend has no direct weight-gradient
// kernel.

#include "nets/avx2/kernels.h"
#include "nets/avx2/simd.h"
#include "nets/direct_forward.h"

namespace alvinn::nets::avx2 {
namespace {

using Forward = DirectForward<Simd, &transpose>;

}  // namespace

bool direct_forward_supported(const ConvGeometry& g) { return Forward::supported(g); }

std::size_t direct_forward_scratch(const ConvGeometry& g) { return Forward::scratch(g); }

void direct_forward(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                    bool input_pixel_major, const float* weights, const float* bias, bool relu,
                    float* rows, float* y, float* scratch) {
  Forward::run(cx, g, batch, input, input_pixel_major, weights, bias, relu, rows, y, scratch);
}

}  // namespace alvinn::nets::avx2
