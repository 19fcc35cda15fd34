#pragma once
// Direct convolution kernels (no column matrix, no packing of the image): the products of a
// convolution with few output channels computed with the image read in place.
//
// With im2col every column element is packed once per GEMM and then used out_c times; for
// this project's convolutions (24–48 output channels on 30×32 images) packing cost as much
// as the multiply-adds. Here the vector lanes run over output channels (a pixel-major
// operand, out_c floats per pixel, is contiguous), and the image values are broadcast
// straight from the NCHW input: a kernel row's taps (or an output row's pixels) lie at
// fixed small offsets from one pointer, so a register tile reads them with no index work.
//
// Each output element is one running sum in a fixed order (the taps or pixels in
// increasing order), computed by one thread: results are the same for any thread count.

#include <cstddef>

#include "nets/im2col.h"

namespace alvinn::nets {

// True when conv_forward_direct handles g on this build (AVX-512, no padding, stride_w 1 or
// 2, output rows ≥ 2 pixels, ≤ 64 output channels).
bool direct_forward_supported(const ConvGeometry& g);

// y (batch NCHW, out_c × out_h × out_w per sample) = act(W ⊛ input + bias) with W
// (out_c × in_c·kh·kw) and bias (out_c) as in nets::Conv2d, relu: max(·, 0). rows is scratch
// for batch·out_h·out_w × out_c floats (the output pixel-major, before its transpose into
// y). Runs on the GEMM's threads, split by sample; each output one sum over the taps in
// increasing order.
void conv_forward_direct(const ConvGeometry& g, int batch, const float* input, const float* weights,
                         const float* bias, bool relu, float* rows, float* y);

// True when conv_weight_grad_direct handles g on this build (AVX-512, no padding, kernel
// 2–7 taps wide, ≤ 64 output channels). Other geometries take the im2col GEMM.
bool direct_weight_grad_supported(const ConvGeometry& g);

// dW[o][c][i][j] = Σ over samples s and output pixels (y, x) of
//   dy_pm[(s·P + y·out_w + x)·out_c + o] · input[s][c][y·stride_h + i][x·stride_w + j],
// P = out_h·out_w: the weight gradient (out_c × in_c·kh·kw, nets::Conv2d's layout) from a
// pixel-major output gradient and the batch NCHW input. Overwrites dw. Runs on the GEMM's
// threads; allocates only on the first call of a larger size (buffers only grow).
void conv_weight_grad_direct(const ConvGeometry& g, int batch, const float* input,
                             const float* dy_pm, float* dw);

}  // namespace alvinn::nets
