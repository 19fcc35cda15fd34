#pragma once
// Elementwise activations (ReLU, tanh, sigmoid) and Flatten. None has parameters; each
// keeps the input sample shape except Flatten, which makes it C·H·W × 1 × 1.

#include "nets/layer.h"

namespace alvinn::nets {

// Which elementwise nonlinearity an Activation layer applies.
enum class ActivationKind { kRelu, kTanh, kSigmoid };

// Name in the architecture grammar: "relu", "tanh", "sigmoid".
const char* activation_name(ActivationKind kind);

// y = f(x) elementwise; the backward uses y (f' is a function of f for all three).
class ActivationLayer final : public Layer {
 public:
  ActivationLayer(SampleShape in, ActivationKind kind) : shape_(in), kind_(kind) {}
  std::string describe() const override { return activation_name(kind_); }
  SampleShape output_shape() const override { return shape_; }
  bool is_relu() const override { return kind_ == ActivationKind::kRelu; }
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;
  ActivationKind kind() const { return kind_; }

 private:
  SampleShape shape_;
  ActivationKind kind_;
};

// Reshapes C×H×W samples to (C·H·W)×1×1; the data are copied unchanged (NCHW order).
class Flatten final : public Layer {
 public:
  explicit Flatten(SampleShape in) : in_(in) {}
  std::string describe() const override { return "flatten"; }
  SampleShape output_shape() const override { return {in_.size(), 1, 1}; }
  void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const override;
  void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                Tensor* dx) const override;

 private:
  SampleShape in_;
};

}  // namespace alvinn::nets
