#include "nets/activations.h"

#include <cmath>
#include <cstring>

#include "nets/relu_select.h"

namespace alvinn::nets {

const char* activation_name(ActivationKind kind) {
  switch (kind) {
    case ActivationKind::kRelu:
      return "relu";
    case ActivationKind::kTanh:
      return "tanh";
    case ActivationKind::kSigmoid:
      return "sigmoid";
  }
  return "?";
}

void ActivationLayer::forward(const LayerContext& /*ctx*/, const Tensor& x, Tensor& y) const {
  const std::size_t n = x.size();
  const float* in = x.data();
  float* out = y.data();
  switch (kind_) {
    case ActivationKind::kRelu:
      for (std::size_t i = 0; i < n; ++i) out[i] = detail::keep_where_positive(in[i], in[i]);
      break;
    case ActivationKind::kTanh:
      for (std::size_t i = 0; i < n; ++i) out[i] = std::tanh(in[i]);
      break;
    case ActivationKind::kSigmoid:
      for (std::size_t i = 0; i < n; ++i) out[i] = 1.0f / (1.0f + std::exp(-in[i]));
      break;
  }
}

void ActivationLayer::backward(const LayerContext& /*ctx*/, const Tensor& x, const Tensor& y,
                               const Tensor& dy, Tensor* dx) const {
  if (dx == nullptr) return;
  const std::size_t n = x.size();
  const float* out = y.data();
  const float* g = dy.data();
  float* d = dx->data();
  switch (kind_) {
    case ActivationKind::kRelu:
      for (std::size_t i = 0; i < n; ++i) d[i] = detail::keep_where_positive(g[i], out[i]);
      break;
    case ActivationKind::kTanh:
      for (std::size_t i = 0; i < n; ++i) d[i] = g[i] * (1.0f - out[i] * out[i]);
      break;
    case ActivationKind::kSigmoid:
      for (std::size_t i = 0; i < n; ++i) d[i] = g[i] * out[i] * (1.0f - out[i]);
      break;
  }
}

void Flatten::forward(const LayerContext& /*ctx*/, const Tensor& x, Tensor& y) const {
  std::memcpy(y.data(), x.data(), x.size() * sizeof(float));
}

void Flatten::backward(const LayerContext& /*ctx*/, const Tensor& /*x*/, const Tensor& /*y*/,
                       const Tensor& dy, Tensor* dx) const {
  if (dx != nullptr) std::memcpy(dx->data(), dy.data(), dy.size() * sizeof(float));
}

}  // namespace alvinn::nets
