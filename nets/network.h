#pragma once
// Network: a sequential stack of layers with one flat parameter vector, and the
// Workspace that holds everything a forward/backward pass of one batch size needs.
//
// The split follows MuJoCo's model/data: a Network is the constant model (layers and
// weights); a Workspace is the mutable per-batch data (activations, their gradients, the
// parameter gradients, scratch) together with how the layers run there: the Compute (backend
// and threads), the activations' layouts and each layer's plan, all decided once by
// Workspace::prepare. After that, forward and backward for any batch ≤ its capacity allocate
// nothing, and passes on several workspaces of one network may run at once.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nets/compute.h"
#include "nets/layer.h"
#include "nets/tensor.h"

namespace alvinn::nets {

class Network;

// Which layouts a workspace may give the activations between layers.
enum class Layouts {
  kFastest,   // pixel-major between layers that both take it (the default; the same bits)
  kNchwOnly,  // every activation NCHW (for inspecting activations)
};

// Buffers and plans of one network for batches up to capacity(). Owned by the caller; one
// workspace per thread of inference.
class Workspace {
 public:
  // Sizes every buffer and makes every layer's plan for batches of up to `batch` samples of
  // `net`, run on cx (which borrows its pool: it must outlive the workspace's use). Allocates.
  void prepare(const Network& net, int batch, const Compute& cx = Compute(),
               Layouts layouts = Layouts::kFastest);
  // Largest batch the workspace holds (0 before prepare).
  int capacity() const { return capacity_; }
  // Where the layers run.
  const Compute& compute() const { return compute_; }
  // The network input: the caller writes samples here and sets its batch size.
  Tensor& input() { return acts_.front(); }
  // The network output (logits etc.) of the last forward.
  const Tensor& output() const { return acts_.back(); }
  // The conditioning input (nets/conditioning.h): one category per sample of the batch,
  // capacity() entries, all 0 after prepare; the caller writes the batch's before forward
  // when the network has conditioning layers (Network::condition_categories() > 0).
  std::span<std::int32_t> condition() { return condition_; }
  std::span<const std::int32_t> condition() const { return condition_; }
  // dLoss/dOutput: the caller (a loss) writes it before Network::backward.
  Tensor& output_grad() { return grads_.back(); }
  // Activation i (0 = input, i+1 = output of layer i); for tests and inspection, in
  // layout(i).
  const Tensor& activation(std::size_t i) const { return acts_.at(i); }
  // Gradient with respect to activation i (i ≥ 1; gradient of the input is not kept), in
  // the same layout as activation i.
  const Tensor& activation_grad(std::size_t i) const { return grads_.at(i); }
  // The layout of activation i: pixel-major only between two layers that both take it; the
  // input and the output are always NCHW.
  Layout layout(std::size_t i) const { return layouts_.at(i); }
  // dLoss/dParams of the last Network::backward, summed over its batch, laid out as
  // Network::params() (what an optimiser step reads).
  std::span<float> param_grads() { return param_grads_; }
  std::span<const float> param_grads() const { return param_grads_; }

  // For Network::forward and backward: layer i's input and output tensors, the gradients
  // of both, and its context.
  Tensor& layer_input(std::size_t i) { return acts_.at(i); }
  Tensor& layer_output(std::size_t i) { return acts_.at(i + 1); }
  Tensor& layer_input_grad(std::size_t i) { return grads_.at(i); }
  Tensor& layer_output_grad(std::size_t i) { return grads_.at(i + 1); }
  LayerContext layer_context(std::size_t i) {
    return {compute_, *plans_.at(i), scratch_.at(i).data(),
            std::span<float>(param_grads_)
                .subspan(grad_offsets_.at(i), grad_offsets_.at(i + 1) - grad_offsets_.at(i)),
            condition_.data()};
  }
  // True when prepared for net (its layers, not only a network of the same shape).
  bool prepared_for(const Network& net) const;

 private:
  int capacity_ = 0;
  Compute compute_;
  const void* network_ = nullptr;  // the first layer of the network prepared for
  std::vector<Layout> layouts_;
  std::vector<std::unique_ptr<LayerPlan>> plans_;
  std::vector<Tensor> acts_;
  std::vector<Tensor> grads_;
  std::vector<AlignedBuffer> scratch_;
  std::vector<float> param_grads_;
  std::vector<std::int32_t> condition_;    // capacity_ categories
  std::vector<std::size_t> grad_offsets_;  // layer i's slice: [offsets[i], offsets[i + 1])
};

// A sequential network; owns its layers and one flat vector of parameters (layer by layer,
// each layer's weights then biases). Constant during forward and backward: everything they
// write is in the Workspace.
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
  // ws.output() with batch n. ws must be prepared for this network (checked). Allocates
  // nothing.
  void forward(Workspace& ws) const;
  // Back-propagates ws.output_grad() (batch n as in the last forward), overwriting
  // ws.param_grads() with dLoss/dParams summed over the batch. Allocates nothing.
  void backward(Workspace& ws) const;

  SampleShape input_shape() const { return input_; }
  // K when the network takes a conditioning input of K categories (its conditioning layers
  // all read K, checked when it is built), 0 when it takes none.
  int condition_categories() const;
  SampleShape output_shape() const;
  std::size_t param_count() const { return params_.size(); }
  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }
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
};

}  // namespace alvinn::nets
