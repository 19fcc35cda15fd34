#pragma once
// Matrix transposition between a sample's channel planes (NCHW: channels × pixels) and
// pixel-major rows (pixels × channels), which the direct convolution kernels
// (nets/conv_direct.h) read and write.

#include <cstddef>

namespace alvinn::nets {

class Compute;

// dst[j·ldd + i] = src[i·lds + j] for i < rows, j < cols, times [keep[i·lds + j] > 0] when
// keep is given (a ReLU's backward mask, laid out like src). Writes only those elements.
// On cx's backend (AVX-512: 16 × 16 register transposes; AVX2: 8 × 8; a scalar loop
// otherwise), on the calling thread; the same results on every backend.
void transpose(const Compute& cx, const float* src, std::ptrdiff_t lds, int rows, int cols,
               float* dst, std::ptrdiff_t ldd, const float* keep = nullptr);

}  // namespace alvinn::nets
