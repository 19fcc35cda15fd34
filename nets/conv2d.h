#pragma once
// Conv2d: 2-D convolution with bias, computed as im2col + one GEMM for the whole batch.

#include "nets/im2col.h"
#include "nets/layer.h"

namespace alvinn::nets {

// Convolution of geometry g (dilation 1). Parameters: weights (out_c × in_c·kh·kw,
// row-major, i.e. [o][c][i][j]) then biases (out_c).
// Scratch per batch N (P = out_h·out_w): the im2col columns (K × N·P) and a channel-major
// output (out_c × N·P) that the GEMM writes (bias and optional ReLU fused) and that is then
// copied to NCHW; for N = 1 the GEMM writes the NCHW output directly. Backward reuses both
// buffers: the second for dY in channel-major order; dW reads forward's columns from the
// first, which then takes the column gradient, pixel-major (N·P × K), that
// col2im_pixel_major sums into dX.
class Conv2d final : public Layer {
 public:
  // relu: apply a ReLU fused into the GEMM's epilogue (the backward masks dY with y > 0).
  explicit Conv2d(const ConvGeometry& g, bool relu = false);
  bool ends_in_relu() const override { return relu_; }
  std::string describe() const override;
  SampleShape output_shape() const override { return {g_.out_c, g_.out_h(), g_.out_w()}; }
  std::size_t param_count() const override;
  std::size_t scratch_floats(int batch) const override;
  void init(std::mt19937_64& rng, InitKind kind) override;
  void forward(const Tensor& x, Tensor& y, float* scratch) override;
  void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                float* scratch) override;
  const ConvGeometry& geometry() const { return g_; }

 private:
  // True when forward runs the direct kernel (nets/conv_direct.h), leaving its output
  // pixel-major in scratch for the backward.
  bool forward_is_direct() const;

  ConvGeometry g_;
  bool relu_;
};

}  // namespace alvinn::nets
