#pragma once
// im2col / col2im: turn a batch convolution into one GEMM (Caffe's trick).
//
// Column layout (for the whole batch at once): a row-major matrix of
//   K = in_c · kernel_h · kernel_w rows  (row index (c·kernel_h + i)·kernel_w + j)
//   P = N · out_h · out_w columns         (column index (n·out_h + oh)·out_w + ow)
// Entry = input(n, c, oh·stride_h − pad_h + i, ow·stride_w − pad_w + j), or 0 where that
// falls into the padding. Then  out(O × P) = weights(O × K) · columns(K × P).

#include <cstddef>

namespace alvinn::nets {

class Compute;

// Geometry of a 2-D convolution (dilation 1). Sizes in pixels / channels. The accessors are
// always inlined: backend sources compiled for AVX-512 call them, and an out-of-line copy of
// theirs could be the one generic code ends up calling (nets/backend.h).
struct ConvGeometry {
  int in_c = 1, in_h = 1, in_w = 1;
  int out_c = 1;
  int kernel_h = 1, kernel_w = 1;
  int stride_h = 1, stride_w = 1;
  int pad_h = 0, pad_w = 0;
  // Output rows / columns; ≤ 0 means the kernel does not fit (see valid()).
  [[gnu::always_inline]] int out_h() const { return (in_h + 2 * pad_h - kernel_h) / stride_h + 1; }
  [[gnu::always_inline]] int out_w() const { return (in_w + 2 * pad_w - kernel_w) / stride_w + 1; }
  // True when every size is positive, padding < kernel, and the output is non-empty.
  bool valid() const;
  // Rows of the column matrix: in_c · kernel_h · kernel_w.
  [[gnu::always_inline]] int col_rows() const { return in_c * kernel_h * kernel_w; }
  // True for 1×1 kernels with stride 1 and no padding, where the columns are the input.
  [[gnu::always_inline]] bool is_pointwise() const {
    return kernel_h == 1 && kernel_w == 1 && stride_h == 1 && stride_w == 1 && pad_h == 0 &&
           pad_w == 0;
  }
};

// All four run on one thread with cx's backend (its vector paths for short rows, the portable
// loops otherwise); every backend gives the same values, and sums each element in the order
// stated, so the same bits.

// Writes the column matrix (col_rows × batch·out_h·out_w) of batch NCHW images in `input`
// into `columns`. For pointwise geometry it is a pure (C, N·HW) permutation. Never
// allocates; `columns` must hold col_rows·batch·out_h·out_w floats.
void im2col(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
            float* columns);

// The adjoint of im2col: overwrites `input_grad` (batch NCHW) with the sum of every column
// entry back at the input pixel it was read from (padding entries are dropped), each pixel's
// terms in kernel-row, then kernel-column order.
void col2im(const Compute& cx, const ConvGeometry& g, int batch, const float* columns,
            float* input_grad);

// The same adjoint for the column matrix stored transposed, pixel-major: `rows` is
// (batch·out_h·out_w) × col_rows, row = output pixel, as the GEMM dColumnsᵀ = dYᵀ·W writes it
// (that layout makes each pixel's kernel row one contiguous read). Overwrites `input_grad`;
// each input pixel sums its terms in increasing output row, then output column.
void col2im_pixel_major(const Compute& cx, const ConvGeometry& g, int batch, const float* rows,
                        float* input_grad);

// The same sums into a pixel-major input_grad (batch × in_h × in_w × in_c) from rows whose
// columns come in (kernel row i, kernel column j, channel c) order, row = output pixel:
// each tap's channels are contiguous in both, so every term is a vector add. Overwrites
// input_grad; each element sums its terms in increasing output row, then output column
// (the order of col2im_pixel_major: the same bits).
void col2im_pixel_major_to_pixel_major(const Compute& cx, const ConvGeometry& g, int batch,
                                       const float* rows, float* input_grad);

}  // namespace alvinn::nets
