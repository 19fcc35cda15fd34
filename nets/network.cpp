#include "nets/network.h"

#include <random>

#include "common/error.h"
#include "nets/activations.h"
#include "nets/conv2d.h"
#include "nets/dense.h"

namespace alvinn::nets {

void Workspace::prepare(const Network& net, int batch) {
  ALVINN_CHECK(batch >= 1);
  const std::size_t count = net.layer_count();
  acts_.clear();
  grads_.clear();
  scratch_.clear();
  acts_.reserve(count + 1);
  grads_.reserve(count + 1);
  scratch_.reserve(count);
  acts_.emplace_back(batch, net.input_shape());
  grads_.emplace_back();  // the input's gradient is never needed
  for (std::size_t i = 0; i < count; ++i) {
    const Layer& l = net.layer(i);
    acts_.emplace_back(batch, l.output_shape());
    grads_.emplace_back(batch, l.output_shape());
    scratch_.emplace_back(l.scratch_floats(batch));
  }
  capacity_ = batch;
  layouts_ = net.layouts_;
}

Network::Network(SampleShape input, std::vector<std::unique_ptr<Layer>> layers)
    : input_(input), layers_(std::move(layers)) {
  ALVINN_CHECK(input_.size() > 0 && !layers_.empty());
  std::size_t total = 0;
  for (const auto& l : layers_) total += l->param_count();
  params_.assign(total, 0.0f);
  grads_.assign(total, 0.0f);
  std::size_t offset = 0;
  for (auto& l : layers_) {
    const std::size_t n = l->param_count();
    l->bind(std::span<float>(params_).subspan(offset, n),
            std::span<float>(grads_).subspan(offset, n));
    offset += n;
  }
  // Consecutive convolutions hand each other pixel-major tensors when both sides' direct
  // kernels can (nets/conv2d.h): no transposes between them, the same results.
  pixel_major_.assign(layers_.size() + 1, false);
  for (std::size_t i = 0; i + 1 < layers_.size(); ++i) {
    auto* a = dynamic_cast<Conv2d*>(layers_[i].get());
    auto* b = dynamic_cast<Conv2d*>(layers_[i + 1].get());
    if (a == nullptr || b == nullptr) continue;
    if (!a->can_give_pixel_major_output() || !b->can_take_pixel_major_input()) continue;
    a->set_pixel_major(a->input_pixel_major(), true);
    b->set_pixel_major(true, false);
    pixel_major_[i + 1] = true;
  }
}

void Network::init(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    InitKind kind = layers_[i]->ends_in_relu() ? InitKind::kHe : InitKind::kXavier;
    if (i + 1 < layers_.size()) {
      const auto* act = dynamic_cast<const ActivationLayer*>(layers_[i + 1].get());
      if (act != nullptr && act->kind() == ActivationKind::kRelu) kind = InitKind::kHe;
    }
    layers_[i]->init(rng, kind);
  }
}

void Network::use_nchw_only() {
  for (auto& l : layers_) {
    if (auto* c = dynamic_cast<Conv2d*>(l.get())) c->set_pixel_major(false, false);
  }
  pixel_major_.assign(layers_.size() + 1, false);
  ++layouts_;
}

SampleShape Network::output_shape() const { return layers_.back()->output_shape(); }

void Network::forward(Workspace& ws) {
  ALVINN_CHECK(ws.acts_.size() == layers_.size() + 1 && ws.layouts_ == layouts_);
  const int n = ws.acts_[0].n();
  ALVINN_CHECK(n >= 1 && n <= ws.capacity_);
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    ws.acts_[i + 1].set_batch(n);
    ws.grads_[i + 1].set_batch(n);
    layers_[i]->forward(ws.acts_[i], ws.acts_[i + 1], ws.scratch_[i].data());
  }
}

void Network::backward(Workspace& ws) {
  ALVINN_CHECK(ws.acts_.size() == layers_.size() + 1 && ws.layouts_ == layouts_);
  for (std::size_t i = layers_.size(); i-- > 0;) {
    // The first layer's input gradient is useless for training: skip that GEMM.
    Tensor* dx = i == 0 ? nullptr : &ws.grads_[i];
    layers_[i]->backward(ws.acts_[i], ws.acts_[i + 1], ws.grads_[i + 1], dx, ws.scratch_[i].data());
  }
}

std::uint64_t Network::forward_macs() const {
  std::uint64_t macs = 0;
  for (const auto& l : layers_) {
    if (const auto* c = dynamic_cast<const Conv2d*>(l.get())) {
      const ConvGeometry& g = c->geometry();
      macs += static_cast<std::uint64_t>(g.out_c) * g.col_rows() * g.out_h() * g.out_w();
    } else if (dynamic_cast<const Dense*>(l.get()) != nullptr) {
      macs += l->param_count() - l->output_shape().c;
    }
  }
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
