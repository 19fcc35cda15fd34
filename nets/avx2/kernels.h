#pragma once
// The AVX2+FMA backend's kernels, declared for its table (nets/backends.cpp); each is defined
// in the nets/avx2 source named beside it and has the contract of its table entry
// (nets/backend.h). Declarations only: the sources are compiled with the x86-64-v3 flags.

#include <cstddef>

#include "nets/backend.h"

namespace alvinn::nets::avx2 {

// Micro-tile: 6 rows × 16 columns (12 ymm accumulators).
inline constexpr int kMr = 6;
inline constexpr int kNr = 16;

// gemm_kernel.cpp
void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const detail::TileStore& store);
void pack_a(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
            float* ap);
void pack_b(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
            float* bp);

// gemm_direct.cpp: the row kernel (few rows, one k block), with the packed path's bits.
bool direct_columns(const detail::StoredProduct& p, int j_begin, int j_end);

// im2col.cpp: short input rows (nets/short_rows.h) in four ymm quarters.
bool im2col(const ConvGeometry& g, int batch, const float* input, float* columns);
bool col2im_pixel_major(const ConvGeometry& g, int batch, const float* rows, float* input_grad);

// transpose.cpp: 8 × 8 register transposes.
void transpose(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
               std::ptrdiff_t ldd, const float* keep);

// conv_direct.cpp: the direct forward.
bool direct_forward_supported(const ConvGeometry& g);
std::size_t direct_forward_scratch(const ConvGeometry& g);
void direct_forward(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                    bool input_pixel_major, const float* weights, const float* bias, bool relu,
                    float* rows, float* y, float* scratch);

}  // namespace alvinn::nets::avx2
