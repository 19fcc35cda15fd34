#pragma once
// The AVX-512 backend's kernels, declared for its table (nets/backends.cpp); each is
// defined in the nets/avx512 source named beside it and has the contract of its table entry
// (nets/backend.h). Declarations only: the sources are compiled with the x86-64-v4 flags.

#include <cstddef>

#include "nets/backend.h"

namespace alvinn::nets::avx512 {

// Micro-tile: 12 rows × 32 columns (24 zmm accumulators).
inline constexpr int kMr = 12;
inline constexpr int kNr = 32;

// gemm_kernel.cpp
void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const detail::TileStore& store);
void micro_kernel_in_place_a(int kc, const float* a, std::ptrdiff_t lda, const float* bp, float* c,
                             std::ptrdiff_t ldc, int mr, int nr, const detail::TileStore& store);
void pack_a(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
            float* ap);
void pack_b(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
            float* bp);

// gemm_direct.cpp: a dot kernel (C = A·Bᵀ with few rows or columns) and a row kernel
// (C = op(A)·B with few rows, or few rows and columns), summing in their own fixed orders.
bool direct_columns(const detail::StoredProduct& p, int j_begin, int j_end);

// im2col.cpp: short input rows (≤ 32 floats, output rows ≤ 16, kernel rows ≤ 16) in
// registers; pixel-major to pixel-major in whole vectors of channels.
bool im2col(const ConvGeometry& g, int batch, const float* input, float* columns);
bool col2im(const ConvGeometry& g, int batch, const float* columns, float* input_grad);
bool col2im_pixel_major(const ConvGeometry& g, int batch, const float* rows, float* input_grad);
bool col2im_pixel_major_to_pixel_major(const ConvGeometry& g, int batch, const float* rows,
                                       float* input_grad);

// im2col_pack.cpp: implicit panels from input rows of ≤ 32 floats (forward) and from runs of
// taps (transposed).
detail::PanelPack forward_panel_packer(const ConvGeometry& g);
detail::PanelPack transposed_panel_packer(const ConvGeometry& g);
bool implicit_im2col_is_fast(const ConvGeometry& g);

// transpose.cpp: 16 × 16 register transposes.
void transpose(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
               std::ptrdiff_t ldd, const float* keep);

// conv_direct.cpp: the direct forward (16 lanes of output channels, 32 registers) and weight
// gradient.
bool direct_forward_supported(const ConvGeometry& g);
std::size_t direct_forward_scratch(const ConvGeometry& g);
void direct_forward(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                    bool input_pixel_major, const float* weights, const float* bias, bool relu,
                    float* rows, float* y, float* scratch);
bool direct_weight_grad_supported(const ConvGeometry& g, bool input_pixel_major);
std::size_t direct_weight_grad_scratch(const ConvGeometry& g, int batch, bool input_pixel_major);
void direct_weight_grad(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                        bool input_pixel_major, const float* dy_pm, float* dw, float* scratch);

// conv_passes.cpp: Conv2d's gradient passes with 16-lane sums.
float gather_grad_row(const float* dy, const float* y, std::ptrdiff_t stride, int samples,
                      int pixels, float* dst);
void bias_grad_pixel_major(const float* rows, int batch, int pixels, int width, float* db);
void channel_major_to_nchw(const float* cm, int batch, int channels, int pixels, float* y);

}  // namespace alvinn::nets::avx512
