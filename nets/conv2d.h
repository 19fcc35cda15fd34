#pragma once
// Conv2d: 2-D convolution with bias, for the whole batch at once: the direct kernels of
// nets/conv_direct.h where the backend has them (unpadded, the built-in CNN's layers: forward
// and dW on AVX-512, the forward on AVX2), else im2col + one GEMM. Which, and in which
// layouts, is decided once per workspace (ConvPlan); every choice sums each element in the
// same order as the others a backend allows together (the same bits in every layout).

#include "nets/im2col.h"
#include "nets/layer.h"

namespace alvinn::nets {

// The paths of one Conv2d in one workspace (Conv2d::plan), and where its scratch areas lie.
// Scratch per batch capacity N (P = out_h·out_w), in 64-byte aligned areas at these float
// offsets:
// - columns at 0 (K × N·P): im2col's columns when they are materialised (by the forward, or
//   by the backward when the forward was direct and dW still needs them); in the backward,
//   the column gradient, pixel-major (N·P × K), that col2im_pixel_major sums into dX (with
//   (i, j, c)-ordered columns and col2im_pixel_major_to_pixel_major for a pixel-major dX);
// - out (out_c × N·P): the output before it goes to NCHW: channel-major from the GEMM (for
//   N = 1 the GEMM writes y directly), or pixel-major from the direct kernel, which the
//   backward then reads as the ReLU's mask (unused when y itself is pixel-major); on the
//   GEMM path the backward reuses it for dY in channel-major order;
// - dy_rows (out_c × N·P, with the direct weight gradient only): dY pixel-major;
// - w_perm (out_c × K, with pixel-major input only): the weights with their columns in
//   (kernel row, kernel column, channel) order, for a pixel-major column gradient;
// - direct: the direct kernels' own buffers (transposed weights, offset tables).
// A pointwise layer (1×1, stride 1, no padding) with one sample reads x as its columns on
// the GEMM paths: that depends on the batch of the call, not on the plan.
struct ConvPlan final : LayerPlan {
  enum class Forward {
    kDirect,    // the direct kernel: pixel-major rows (y itself, or the out area and NCHW y)
    kImplicit,  // GEMM on implicit im2col panels (the column matrix is never stored)
    kColumns,   // im2col, then the GEMM; the columns stay for a kColumns weight gradient
  };
  enum class WeightGrad {
    kDirect,    // dY pixel-major (masked), the direct kernel, then dX = dY·W and col2im
    kImplicit,  // dY channel-major, GEMM on transposed implicit panels
    kColumns,   // dY channel-major, GEMM on the column matrix (built here after kDirect)
  };
  Forward forward = Forward::kColumns;
  WeightGrad weight_grad = WeightGrad::kColumns;
  // The pixel-major dY's ReLU mask is the forward's pixel-major rows (y, or the out area),
  // not y read during the transpose.
  bool mask_from_rows = false;
  std::size_t out = 0, dy_rows = 0, w_perm = 0, direct = 0;
};

// Convolution of geometry g (dilation 1). Parameters: weights (out_c × in_c·kh·kw,
// row-major, i.e. [o][c][i][j]) then biases (out_c). Reads and writes NCHW, and pixel-major
// (N, H, W, C) where accepts/produces say (the direct kernels read and write it, so neither
// side of an edge between two convolutions transposes).
class Conv2d final : public Layer {
 public:
  // relu: apply a ReLU fused into the output's final write (the backward masks dY with y > 0).
  explicit Conv2d(const ConvGeometry& g, bool relu = false);
  bool ends_in_relu() const override { return relu_; }
  std::string describe() const override;
  SampleShape output_shape() const override { return {g_.out_c, g_.out_h(), g_.out_w()}; }
  std::size_t param_count() const override;
  std::uint64_t forward_macs() const override;
  void init(std::mt19937_64& rng, InitKind kind) override;
  // Pixel-major input where the forward is direct and dW takes the direct kernel on it, and
  // on NCHW too dW is on the packed path: then both layouts sum every element in the same
  // order.
  bool accepts(Layout input, const Compute& cx) const override;
  // A pixel-major output is the direct forward's rows; its gradient comes back pixel-major,
  // which only the direct weight-gradient path reads.
  bool produces(Layout output, Layout input, const Compute& cx) const override;
  std::unique_ptr<LayerPlan> plan(const PlanRequest& request) const override;
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;
  const ConvGeometry& geometry() const { return g_; }

 private:
  // The plan's forward is direct for this input layout on cx (see conv2d.cpp).
  bool forward_is_direct(const Compute& cx, bool input_pixel_major) const;
  // dW on NCHW input takes the direct kernel or implicit panels (the packed path), not the
  // forward's materialised columns.
  bool nchw_weight_grad_packed(const Compute& cx) const;

  ConvGeometry g_;
  bool relu_;
};

}  // namespace alvinn::nets
