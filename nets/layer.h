#pragma once
// Layer: one stage of a sequential network, with forward and backward passes.
//
// A layer keeps its constant description (shapes) and views (spans) of its parameters and
// their gradients; the storage of those belongs to the Network, which lays all parameters
// out in one flat vector (what the optimiser and the model file see). Per-batch buffers
// (activations, im2col columns) live in the Workspace; a layer only says how many scratch
// floats it needs. forward/backward never allocate.

#include <cstddef>
#include <memory>
#include <random>
#include <span>
#include <string>

#include "nets/tensor.h"

namespace alvinn::nets {

// How a layer's weights are initialised: He (for ReLU-fed layers) or Xavier (tanh,
// sigmoid, linear outputs). Both uniform; biases start at 0.
enum class InitKind { kHe, kXavier };

class Layer {
 public:
  virtual ~Layer() = default;

  // Short description in the architecture grammar, e.g. "conv 5x5 24 s2" or "relu".
  virtual std::string describe() const = 0;
  // Shape of one output sample for the input shape given at construction.
  virtual SampleShape output_shape() const = 0;
  // Number of parameters (weights then biases); 0 for parameter-free layers.
  virtual std::size_t param_count() const { return 0; }
  // Scratch floats the layer needs per forward+backward for a batch of `batch` samples;
  // the workspace keeps them alive between forward and backward.
  virtual std::size_t scratch_floats(int /*batch*/) const { return 0; }

  // Points the layer at its parameters and gradients (each param_count() floats), owned
  // by the network. Called by the network before any forward.
  void bind(std::span<float> params, std::span<float> grads) {
    params_ = params;
    grads_ = grads;
  }
  // True when the layer applies a ReLU to its own output (fused into its GEMM).
  virtual bool ends_in_relu() const { return false; }
  // Fills the parameters from rng (fan-in / fan-out of this layer). No-op without params.
  virtual void init(std::mt19937_64& /*rng*/, InitKind /*kind*/) {}

  // y = f(x) for the batch x.n(); y has already been set to x.n() samples of
  // output_shape(). scratch holds scratch_floats(capacity) floats.
  virtual void forward(const Tensor& x, Tensor& y, float* scratch) = 0;
  // Given dL/dy, overwrites the parameter gradients with dL/dparams (summed over the
  // batch) and, if dx is non-null, writes dL/dx. x, y and scratch are as forward left them.
  virtual void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                        float* scratch) = 0;

  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }
  std::span<float> grads() { return grads_; }
  std::span<const float> grads() const { return grads_; }

 protected:
  std::span<float> params_;
  std::span<float> grads_;
};

// Uniform float in [-limit, limit] from rng, computed from raw bits so it is identical
// on every standard library (std::uniform_real_distribution is not).
float uniform_symmetric(std::mt19937_64& rng, float limit);

}  // namespace alvinn::nets
