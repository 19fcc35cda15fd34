// The conditioning layers (conditioning.h): plain copies, no GEMM, the same on every backend.
#include "nets/conditioning.h"

#include <algorithm>

#include "common/error.h"

namespace alvinn::nets {
namespace {

// The category of sample s (ctx.condition is null: every sample is category 0).
int category(const LayerContext& ctx, int s) {
  return ctx.condition != nullptr ? ctx.condition[s] : 0;
}

}  // namespace

ConditionConcat::ConditionConcat(SampleShape in, int categories)
    : features_(in.size()), k_(categories) {
  ALVINN_CHECK(features_ > 0 && k_ >= 1);
}

void ConditionConcat::forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const {
  const int n = x.n(), f = features_, out = f + k_;
  for (int s = 0; s < n; ++s) {
    const float* src = x.data() + static_cast<std::size_t>(s) * f;
    float* dst = y.data() + static_cast<std::size_t>(s) * out;
    std::copy(src, src + f, dst);
    std::fill(dst + f, dst + out, 0.0f);
    const int c = category(ctx, s);
    if (c >= 0 && c < k_) dst[f + c] = 1.0f;
  }
}

void ConditionConcat::backward(const LayerContext& /*ctx*/, const Tensor& x, const Tensor& /*y*/,
                               const Tensor& dy, Tensor* dx) const {
  if (dx == nullptr) return;
  const int n = x.n(), f = features_, out = f + k_;
  for (int s = 0; s < n; ++s) {
    const float* src = dy.data() + static_cast<std::size_t>(s) * out;
    std::copy(src, src + f, dx->data() + static_cast<std::size_t>(s) * f);
  }
}

ConditionSelect::ConditionSelect(SampleShape in, int categories)
    : block_(categories >= 1 ? in.size() / categories : 0), k_(categories) {
  ALVINN_CHECK(k_ >= 1 && block_ > 0 && block_ * k_ == in.size());
}

void ConditionSelect::forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const {
  const int n = x.n(), m = block_;
  const std::size_t in = static_cast<std::size_t>(m) * k_;
  for (int s = 0; s < n; ++s) {
    float* dst = y.data() + static_cast<std::size_t>(s) * m;
    const int c = category(ctx, s);
    if (c < 0 || c >= k_) {
      std::fill(dst, dst + m, 0.0f);
      continue;
    }
    const float* src = x.data() + s * in + static_cast<std::size_t>(c) * m;
    std::copy(src, src + m, dst);
  }
}

void ConditionSelect::backward(const LayerContext& ctx, const Tensor& x, const Tensor& /*y*/,
                               const Tensor& dy, Tensor* dx) const {
  if (dx == nullptr) return;
  const int n = x.n(), m = block_;
  const std::size_t in = static_cast<std::size_t>(m) * k_;
  for (int s = 0; s < n; ++s) {
    float* dst = dx->data() + s * in;
    std::fill(dst, dst + in, 0.0f);
    const int c = category(ctx, s);
    if (c < 0 || c >= k_) continue;
    const float* src = dy.data() + static_cast<std::size_t>(s) * m;
    std::copy(src, src + m, dst + static_cast<std::size_t>(c) * m);
  }
}

}  // namespace alvinn::nets
