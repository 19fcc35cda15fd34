#pragma once
// Dense (fully connected) layer: y = x · Wᵀ + b over flattened samples.

#include "nets/layer.h"

namespace alvinn::nets {

// Fully connected layer from in.size() inputs (any sample shape, read flat in NCHW order)
// to `outputs` units, optionally followed by a ReLU fused into the GEMM's epilogue.
// Parameters: W (outputs × inputs, row-major) then b (outputs). With the ReLU, the
// backward masks dY into scratch (batch × outputs floats).
class Dense final : public Layer {
 public:
  Dense(SampleShape in, int outputs, bool relu = false);
  bool ends_in_relu() const override { return relu_; }
  std::string describe() const override;
  SampleShape output_shape() const override { return {outputs_, 1, 1}; }
  std::size_t param_count() const override;
  std::uint64_t forward_macs() const override;
  void init(std::mt19937_64& rng, InitKind kind) override;
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;

 protected:
  std::size_t scratch_floats(int batch) const override;

 private:
  int inputs_;
  int outputs_;
  bool relu_;
};

}  // namespace alvinn::nets
