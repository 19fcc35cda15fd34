#pragma once
// Direct convolution kernels (no column matrix, no packing of the image): the products of a
// convolution with few output channels computed with the image read in place.
//
// With im2col every column element is packed once per GEMM and then used out_c times; for
// this project's convolutions (24–48 output channels on 30×32 images) packing cost as much
// as the multiply-adds. Here the vector lanes run over output channels (a pixel-major
// operand, out_c floats per pixel, is contiguous), and the image values are broadcast
// straight from the input: a run of taps (a kernel row in NCHW, a run of channels in the
// pixel-major layout) or an output row's pixels lie at fixed offsets from one pointer, so a
// register tile reads them with no index work.
//
// Every output element is summed as the GEMM's packed path sums it (nets/gemm.h: the same k
// blocks, the same operations in the same order; the path nets::gemm takes for products on
// implicit im2col panels), by one thread: results are bit for bit those of that path on the
// same backend, for any thread count and either input layout. The forward kernels exist on
// the AVX-512 (16 lanes, 32 registers) and AVX2 (8 lanes, 16 registers: smaller tiles)
// backends, the weight-gradient kernels on AVX-512 only (nets/avx512, nets/avx2); elsewhere
// the *_supported predicates are false and the layers keep the GEMM.

#include <cstddef>

#include "nets/im2col.h"

namespace alvinn::nets {

class Compute;

// True when conv_forward_direct handles g on cx's backend: AVX-512 or AVX2, no padding,
// stride_w 1 or 2, output rows ≥ 2 pixels, ≤ 64 output channels (AVX2: ≤ 56).
bool direct_forward_supported(const Compute& cx, const ConvGeometry& g);

// Floats of scratch conv_forward_direct needs (the transposed weights and the tap table);
// 0 where it is not supported.
std::size_t conv_forward_direct_scratch(const Compute& cx, const ConvGeometry& g);

// Layouts: a batch is NCHW, or pixel-major (N, H, W, C: each pixel's channels contiguous,
// the layout convolutions hand each other inside a network, see nets::Conv2d).
//
// rows (pixel-major output, (batch·out_h·out_w) × out_c) = act(W ⊛ input + bias) with W
// (out_c × in_c·kh·kw) and bias (out_c) as in nets::Conv2d, relu: max(·, 0); and the same
// output NCHW in y unless y is null. input is NCHW, or pixel-major if input_pixel_major.
// scratch: conv_forward_direct_scratch(cx, g) floats, 64-byte aligned. rows, y and scratch
// must not overlap each other or the inputs. Runs on cx's threads, split by sample;
// allocates nothing. Checked: direct_forward_supported(cx, g).
void conv_forward_direct(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                         bool input_pixel_major, const float* weights, const float* bias, bool relu,
                         float* rows, float* y, float* scratch);

// True when conv_weight_grad_direct handles g with that input layout on cx's backend:
// AVX-512, no padding, ≤ 64 output channels, and a register tile of a run of consecutive
// input floats × the channels: on NCHW input a kernel row (2–7 taps wide, and not 7 taps
// with 49–64 channels), on pixel-major input 2–7 channels dividing in_c.
bool direct_weight_grad_supported(const Compute& cx, const ConvGeometry& g,
                                  bool input_pixel_major = false);

// Floats of scratch conv_weight_grad_direct needs for batch (the pixel table and the
// transposed gradient); 0 where it is not supported.
std::size_t conv_weight_grad_direct_scratch(const Compute& cx, const ConvGeometry& g, int batch,
                                            bool input_pixel_major = false);

// dW[o][c][i][j] = Σ over samples s and output pixels (y, x) of
//   dy_pm[(s·P + y·out_w + x)·out_c + o] · input[s][c][y·stride_h + i][x·stride_w + j],
// P = out_h·out_w: the weight gradient (out_c × in_c·kh·kw, nets::Conv2d's layout) from a
// pixel-major output gradient and the batch input (< 2³¹ floats; NCHW, or pixel-major if
// input_pixel_major). Overwrites dw. scratch: conv_weight_grad_direct_scratch(cx, g, batch,
// input_pixel_major) floats, 64-byte aligned, not overlapping the others. Runs on cx's
// threads; allocates nothing. Checked: direct_weight_grad_supported.
void conv_weight_grad_direct(const Compute& cx, const ConvGeometry& g, int batch,
                             const float* input, bool input_pixel_major, const float* dy_pm,
                             float* dw, float* scratch);

}  // namespace alvinn::nets
