#pragma once
// Network: a sequential stack of layers with one flat parameter vector, and the
// Workspace that holds everything a forward/backward pass of one batch size needs.
//
// The split follows MuJoCo's model/data: a Network is the constant-shaped model (layers
// and weights); a Workspace is the mutable per-batch data (activations, their gradients,
// im2col scratch). After Workspace::prepare(net, batch), forward and backward for any
// batch ≤ that size allocate nothing.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nets/layer.h"
#include "nets/tensor.h"

namespace alvinn::nets {

class Network;

// Buffers of one network for batches up to capacity(). Owned by the caller; one
// workspace per thread of inference.
class Workspace {
 public:
  // Sizes every buffer for batches of up to `batch` samples of `net` (allocates).
  void prepare(const Network& net, int batch);
  // Largest batch the workspace holds (0 before prepare).
  int capacity() const { return capacity_; }
  // The network input: the caller writes samples here and sets its batch size.
  Tensor& input() { return acts_.front(); }
  // The network output (logits etc.) of the last forward.
  const Tensor& output() const { return acts_.back(); }
  // dLoss/dOutput: the caller (a loss) writes it before Network::backward.
  Tensor& output_grad() { return grads_.back(); }
  // Activation i (0 = input, i+1 = output of layer i); for tests and inspection. Between
  // two convolutions it may be pixel-major (N, H, W, C) instead of NCHW: see
  // Network::pixel_major(i).
  const Tensor& activation(std::size_t i) const { return acts_.at(i); }
  // Gradient with respect to activation i (i ≥ 1; gradient of the input is not kept), in
  // the same layout as activation i.
  const Tensor& activation_grad(std::size_t i) const { return grads_.at(i); }

 private:
  friend class Network;
  int capacity_ = 0;
  int layouts_ = -1;  // Network::layouts_ when prepared (a change needs a new prepare)
  std::vector<Tensor> acts_;
  std::vector<Tensor> grads_;
  std::vector<AlignedBuffer> scratch_;
};

// A sequential network; owns its layers and one flat vector of parameters (layer by
// layer, each layer's weights then biases) and one of gradients of the same size.
class Network {
 public:
  // Takes the layers (each constructed for the previous one's output shape; checked).
  Network(SampleShape input, std::vector<std::unique_ptr<Layer>> layers);
  Network(Network&&) noexcept = default;
  Network& operator=(Network&&) noexcept = default;

  // Initialises every layer from one seeded generator: He for layers whose output goes
  // into a ReLU, Xavier otherwise; biases 0. Same seed → same weights, everywhere.
  void init(std::uint64_t seed);

  // Runs the layers on ws.input() (its current batch n ≤ ws.capacity()); the result is
  // ws.output() with batch n. Allocates nothing.
  void forward(Workspace& ws);
  // Back-propagates ws.output_grad() (batch n as in the last forward), overwriting
  // grads() with dLoss/dParams summed over the batch. Allocates nothing.
  void backward(Workspace& ws);

  SampleShape input_shape() const { return input_; }
  SampleShape output_shape() const;
  // True when activation i (and its gradient) is pixel-major (N, H, W, C) rather than
  // NCHW: the edges between two convolutions whose direct kernels take that layout. The
  // input and the output are always NCHW.
  bool pixel_major(std::size_t i) const { return pixel_major_.at(i); }
  // Makes every activation NCHW (for inspecting activations; results stay the same bits).
  // Workspaces prepared before must be prepared again (forward and backward check).
  void use_nchw_only();
  std::size_t param_count() const { return params_.size(); }
  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }
  std::span<float> grads() { return grads_; }
  std::span<const float> grads() const { return grads_; }
  std::size_t layer_count() const { return layers_.size(); }
  Layer& layer(std::size_t i) { return *layers_.at(i); }
  const Layer& layer(std::size_t i) const { return *layers_.at(i); }
  // Multiply-adds of one forward sample (GEMM work of conv and dense layers).
  std::uint64_t forward_macs() const;
  // One line per layer with output shape and parameter count, for humans.
  std::string summary() const;

 private:
  SampleShape input_;
  std::vector<std::unique_ptr<Layer>> layers_;
  std::vector<float> params_;
  std::vector<float> grads_;
  friend class Workspace;
  std::vector<bool> pixel_major_;
  int layouts_ = 0;  // bumped by every change of the layers' layouts
};

}  // namespace alvinn::nets
