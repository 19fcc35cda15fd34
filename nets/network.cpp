#include "nets/network.h"

#include <random>

#include "common/error.h"

namespace alvinn::nets {

std::unique_ptr<LayerPlan> Layer::plan(const PlanRequest& request) const {
  ALVINN_CHECK(accepts(request.input, request.compute) &&
               produces(request.output, request.input, request.compute));
  auto p = std::make_unique<LayerPlan>();
  p->input = request.input;
  p->output = request.output;
  p->scratch_floats = scratch_floats(request.batch);
  return p;
}

void Workspace::prepare(const Network& net, int batch, const Compute& cx, Layouts layouts) {
  ALVINN_CHECK(batch >= 1);
  const std::size_t count = net.layer_count();
  // An edge is pixel-major when the layer before writes that layout (given its own input's)
  // and the layer after reads it: consecutive convolutions whose direct kernels take it.
  layouts_.assign(count + 1, Layout::kNchw);
  for (std::size_t i = 0; layouts == Layouts::kFastest && i + 1 < count; ++i) {
    if (net.layer(i).produces(Layout::kPixelMajor, layouts_[i], cx) &&
        net.layer(i + 1).accepts(Layout::kPixelMajor, cx)) {
      layouts_[i + 1] = Layout::kPixelMajor;
    }
  }
  plans_.clear();
  acts_.clear();
  grads_.clear();
  scratch_.clear();
  plans_.reserve(count);
  acts_.reserve(count + 1);
  grads_.reserve(count + 1);
  scratch_.reserve(count);
  acts_.emplace_back(batch, net.input_shape());
  grads_.emplace_back();  // the input's gradient is never needed
  for (std::size_t i = 0; i < count; ++i) {
    const Layer& l = net.layer(i);
    plans_.push_back(l.plan(PlanRequest{batch, layouts_[i], layouts_[i + 1], cx}));
    acts_.emplace_back(batch, l.output_shape());
    grads_.emplace_back(batch, l.output_shape());
    scratch_.emplace_back(plans_.back()->scratch_floats);
  }
  grad_offsets_.assign(1, 0);
  for (std::size_t i = 0; i < count; ++i) {
    grad_offsets_.push_back(grad_offsets_.back() + net.layer(i).param_count());
  }
  param_grads_.assign(net.param_count(), 0.0f);
  condition_.assign(static_cast<std::size_t>(batch), 0);
  capacity_ = batch;
  compute_ = cx;
  network_ = &net.layer(0);
}

bool Workspace::prepared_for(const Network& net) const {
  return network_ != nullptr && network_ == &net.layer(0) && plans_.size() == net.layer_count();
}

Network::Network(SampleShape input, std::vector<std::unique_ptr<Layer>> layers)
    : input_(input), layers_(std::move(layers)) {
  ALVINN_CHECK(input_.size() > 0 && !layers_.empty());
  std::size_t total = 0;
  int k = 0;
  for (const auto& l : layers_) {
    total += l->param_count();
    const int lk = l->condition_categories();
    ALVINN_CHECK_MSG(lk == 0 || k == 0 || lk == k, "conditioning layers disagree on K");
    if (lk > 0) k = lk;
  }
  params_.assign(total, 0.0f);
  std::size_t offset = 0;
  for (auto& l : layers_) {
    const std::size_t n = l->param_count();
    l->bind(std::span<float>(params_).subspan(offset, n));
    offset += n;
  }
}

void Network::init(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const bool into_relu =
        layers_[i]->ends_in_relu() || (i + 1 < layers_.size() && layers_[i + 1]->is_relu());
    layers_[i]->init(rng, into_relu ? InitKind::kHe : InitKind::kXavier);
  }
}

SampleShape Network::output_shape() const { return layers_.back()->output_shape(); }

int Network::condition_categories() const {
  for (const auto& l : layers_)
    if (l->condition_categories() > 0) return l->condition_categories();
  return 0;
}

void Network::forward(Workspace& ws) const {
  ALVINN_CHECK(ws.prepared_for(*this));
  const int n = ws.input().n();
  ALVINN_CHECK(n >= 1 && n <= ws.capacity());
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    ws.layer_output(i).set_batch(n);
    ws.layer_output_grad(i).set_batch(n);
    layers_[i]->forward(ws.layer_context(i), ws.layer_input(i), ws.layer_output(i));
  }
}

void Network::backward(Workspace& ws) const {
  ALVINN_CHECK(ws.prepared_for(*this));
  for (std::size_t i = layers_.size(); i-- > 0;) {
    // The first layer's input gradient is useless for training: skip that GEMM.
    Tensor* dx = i == 0 ? nullptr : &ws.layer_input_grad(i);
    layers_[i]->backward(ws.layer_context(i), ws.layer_input(i), ws.layer_output(i),
                         ws.layer_output_grad(i), dx);
  }
}

std::uint64_t Network::forward_macs() const {
  std::uint64_t macs = 0;
  for (const auto& l : layers_) macs += l->forward_macs();
  return macs;
}

std::string Network::summary() const {
  std::string s = "in " + input_.str() + "\n";
  for (const auto& l : layers_) {
    s += "  " + l->describe() + " -> " + l->output_shape().str();
    if (l->param_count() > 0) s += "  (" + std::to_string(l->param_count()) + " params)";
    s += "\n";
  }
  s += "  total " + std::to_string(params_.size()) + " params\n";
  return s;
}

}  // namespace alvinn::nets
