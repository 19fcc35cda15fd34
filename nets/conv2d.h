#pragma once
// Conv2d: 2-D convolution with bias, for the whole batch at once: the direct kernels of
// nets/conv_direct.h where they apply (unpadded, the built-in CNN's layers: forward and dW on
// AVX-512, the forward on AVX2), else im2col + one GEMM. Both sum every element in the same
// order (same results).

#include "nets/im2col.h"
#include "nets/layer.h"

namespace alvinn::nets {

// Convolution of geometry g (dilation 1). Parameters: weights (out_c × in_c·kh·kw,
// row-major, i.e. [o][c][i][j]) then biases (out_c).
// Scratch per batch N (P = out_h·out_w), in 64-byte aligned areas (scratch_layout):
// - columns (K × N·P): im2col's columns when they are materialised (by the forward, or by
//   the backward when the forward was direct and dW still needs them); in the backward, the
//   column gradient, pixel-major (N·P × K), that col2im_pixel_major sums into dX (with
//   (i, j, c)-ordered columns and col2im_pixel_major_to_pixel_major for a pixel-major dX);
// - out (out_c × N·P): the output before it goes to NCHW: channel-major from the GEMM
//   (for N = 1 the GEMM writes y directly), or pixel-major from the direct kernel, which the
//   backward then reads as the ReLU's mask (unused when y itself is pixel-major); on the
//   GEMM path the backward reuses it for dY in channel-major order;
// - dy_rows (out_c × N·P, only where the direct weight-gradient kernel applies): dY
//   pixel-major;
// - w_perm (out_c × K, only with pixel-major input): the weights with their columns in
//   (kernel row, kernel column, channel) order, for a pixel-major column gradient;
// - direct: the direct kernels' own buffers (transposed weights, offset tables).
class Conv2d final : public Layer {
 public:
  // relu: apply a ReLU fused into the output's final write (the backward masks dY with y > 0).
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

  // Layouts: by default x, y, dx and dy are NCHW. Between two convolutions the network
  // (nets::Network) switches the tensors to pixel-major (N, H, W, C): the direct kernels
  // read and write that layout, so neither layer transposes. Results are the same bits.
  bool can_take_pixel_major_input() const;
  // True when the output can be pixel-major (given the input layout set so far).
  bool can_give_pixel_major_output() const;
  bool input_pixel_major() const { return in_pm_; }
  bool output_pixel_major() const { return out_pm_; }

 private:
  // True when forward runs the direct kernel (nets/conv_direct.h), leaving its output
  // pixel-major (in scratch, or as y) for the backward.
  bool forward_is_direct() const;
  // True when dW on NCHW input takes the direct kernel or implicit panels (the packed
  // path), not the forward's materialised columns.
  bool nchw_weight_grad_packed() const;

  // Sets the input and output layouts (checked against the predicates above). Only the
  // network does, for both sides of an edge at once and before a workspace is prepared
  // (scratch_floats depends on the layouts).
  friend class Network;
  void set_pixel_major(bool input, bool output);

  // Float offsets of the scratch areas for a batch (see the class comment) and the total.
  struct Scratch {
    std::size_t out = 0, dy_rows = 0, w_perm = 0, direct = 0, total = 0;
  };
  Scratch scratch_layout(int batch) const;

  ConvGeometry g_;
  bool relu_;
  bool in_pm_ = false;
  bool out_pm_ = false;
};

}  // namespace alvinn::nets
