#pragma once
// Layer: one stage of a sequential network, with forward and backward passes.
//
// A layer keeps its constant description (shapes) and a view (span) of its parameters, whose
// storage belongs to the Network, which lays all parameters out in one flat vector (what the
// optimiser and the model file see). Everything a pass writes lives in the Workspace: how a
// layer runs (its paths, its tensors' layouts, its scratch, decided once by plan()), the
// per-batch buffers (activations, im2col columns) and the parameter gradients, handed to
// backward through LayerContext. So the layer and the network stay constant during a pass,
// and passes on several workspaces may run at once. forward/backward never allocate.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "nets/compute.h"
#include "nets/tensor.h"

namespace alvinn::nets {

// How a layer's weights are initialised: He (for ReLU-fed layers) or Xavier (tanh,
// sigmoid, linear outputs). Both uniform; biases start at 0.
enum class InitKind { kHe, kXavier };

// The layout of an activation (and of its gradient): NCHW (nets/tensor.h), or pixel-major
// (N, H, W, C), which consecutive convolutions hand each other where their direct kernels
// read and write it (no transposes between them; the same bits).
enum class Layout { kNchw, kPixelMajor };

// What a plan is made for: batches of up to `batch` samples with these layouts, on cx.
struct PlanRequest {
  int batch;
  Layout input;   // x and dx
  Layout output;  // y and dy
  const Compute& compute;
};

// How a layer runs in one workspace, made once by Layer::plan; forward and backward read it.
// Layers with choices of their own derive from it (nets::ConvPlan).
struct LayerPlan {
  virtual ~LayerPlan() = default;
  Layout input = Layout::kNchw;
  Layout output = Layout::kNchw;
  std::size_t scratch_floats = 0;  // kept alive by the workspace between forward and backward
};

// What forward and backward get besides tensors: where to run (the workspace's Compute),
// the layer's plan, its scratch (plan.scratch_floats floats, 64-byte aligned) and where
// backward writes dL/dparams (param_count() floats, the layer's slice of the workspace's
// gradient vector).
struct LayerContext {
  const Compute& compute;
  const LayerPlan& plan;
  float* scratch;
  std::span<float> grads;
  // The batch's conditioning categories, one per sample (nets/conditioning.h); null: all 0.
  const std::int32_t* condition = nullptr;
};

class Layer {
 public:
  virtual ~Layer() = default;

  // Short description in the architecture grammar, e.g. "conv 5x5 24 s2" or "relu".
  virtual std::string describe() const = 0;
  // Shape of one output sample for the input shape given at construction.
  virtual SampleShape output_shape() const = 0;
  // Number of parameters (weights then biases); 0 for parameter-free layers.
  virtual std::size_t param_count() const { return 0; }
  // Multiply-adds of one forward sample in its products (conv and dense layers).
  virtual std::uint64_t forward_macs() const { return 0; }

  // Points the layer at its parameters (param_count() floats), owned by the network. Called
  // by the network before any forward.
  void bind(std::span<float> params) { params_ = params; }
  // True when the layer applies a ReLU to its own output (fused into its GEMM).
  virtual bool ends_in_relu() const { return false; }
  // The number of conditioning categories the layer reads (nets/conditioning.h); 0 for a
  // layer that reads none.
  virtual int condition_categories() const { return 0; }
  // True when the layer is a plain ReLU of its input (so the layer before it feeds a ReLU).
  virtual bool is_relu() const { return false; }
  // Fills the parameters from rng (fan-in / fan-out of this layer). No-op without params.
  virtual void init(std::mt19937_64& /*rng*/, InitKind /*kind*/) {}

  // Layouts the layer reads its input in on cx (NCHW always), and writes its output in given
  // the input's layout (NCHW always). The network asks both sides of an edge before making it
  // pixel-major.
  virtual bool accepts(Layout input, const Compute& /*cx*/) const { return input == Layout::kNchw; }
  virtual bool produces(Layout output, Layout /*input*/, const Compute& /*cx*/) const {
    return output == Layout::kNchw;
  }
  // The plan for a request whose layouts accepts/produces allow (checked). The default: the
  // requested layouts and scratch_floats(batch).
  virtual std::unique_ptr<LayerPlan> plan(const PlanRequest& request) const;

  // y = f(x) for the batch x.n() (≤ the plan's batch); y has already been set to x.n()
  // samples of output_shape(). ctx.plan is this layer's plan.
  virtual void forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const = 0;
  // Given dL/dy, overwrites ctx.grads with dL/dparams (summed over the batch) and, if dx
  // is non-null, writes dL/dx. x, y and the scratch are as forward left them.
  virtual void backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                        Tensor* dx) const = 0;

  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }

 protected:
  // Scratch floats the default plan gives for a batch of `batch` samples.
  virtual std::size_t scratch_floats(int /*batch*/) const { return 0; }

  std::span<float> params_;
};

// One layer run on its own, outside a network (tests, benchmarks): its plan for NCHW tensors
// of up to `batch` samples on cx, that plan's scratch and the parameter gradients. Borrows
// the layer (and cx's pool).
class StandaloneLayer {
 public:
  StandaloneLayer(const Layer& layer, int batch, const Compute& cx = Compute())
      : layer_(layer),
        cx_(cx),
        plan_(layer.plan(PlanRequest{batch, Layout::kNchw, Layout::kNchw, cx})),
        scratch_(plan_->scratch_floats),
        grads_(layer.param_count(), 0.0f) {}
  // Layer::forward and backward with this plan and scratch (x.n() ≤ batch).
  void forward(const Tensor& x, Tensor& y) { layer_.forward(context(), x, y); }
  void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx) {
    layer_.backward(context(), x, y, dy, dx);
  }
  // dL/dparams of the last backward.
  std::span<const float> grads() const { return grads_; }
  // The conditioning categories of the next passes (one per sample; borrowed; null = all 0).
  void set_condition(const std::int32_t* categories) { condition_ = categories; }

 private:
  LayerContext context() { return {cx_, *plan_, scratch_.data(), grads_, condition_}; }
  const Layer& layer_;
  Compute cx_;
  std::unique_ptr<LayerPlan> plan_;
  AlignedBuffer scratch_;
  std::vector<float> grads_;
  const std::int32_t* condition_ = nullptr;
};

// Uniform float in [-limit, limit] from rng, computed from raw bits so it is identical
// on every standard library (std::uniform_real_distribution is not).
float uniform_symmetric(std::mt19937_64& rng, float limit);

}  // namespace alvinn::nets
