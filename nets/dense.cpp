#include "nets/dense.h"

#include <cmath>

#include "common/error.h"
#include "nets/gemm.h"
#include "nets/relu_select.h"

namespace alvinn::nets {

float uniform_symmetric(std::mt19937_64& rng, float limit) {
  // 24 random bits → [0, 1) exactly representable in float, then to [-limit, limit).
  const double u = static_cast<double>(rng() >> 40) / static_cast<double>(1u << 24);
  return static_cast<float>((2.0 * u - 1.0) * limit);
}

Dense::Dense(SampleShape in, int outputs, bool relu)
    : inputs_(in.size()), outputs_(outputs), relu_(relu) {
  ALVINN_CHECK(inputs_ > 0 && outputs_ > 0);
}

std::string Dense::describe() const {
  return "fc " + std::to_string(outputs_) + (relu_ ? " relu" : "");
}

std::size_t Dense::param_count() const {
  return static_cast<std::size_t>(outputs_) * inputs_ + outputs_;
}

std::uint64_t Dense::forward_macs() const { return static_cast<std::uint64_t>(outputs_) * inputs_; }

std::size_t Dense::scratch_floats(int batch) const {
  return relu_ ? static_cast<std::size_t>(batch) * outputs_ : 0;
}

void Dense::init(std::mt19937_64& rng, InitKind kind) {
  const float limit =
      kind == InitKind::kHe ? std::sqrt(6.0f / inputs_) : std::sqrt(6.0f / (inputs_ + outputs_));
  const std::size_t weights = static_cast<std::size_t>(outputs_) * inputs_;
  for (std::size_t i = 0; i < weights; ++i) params_[i] = uniform_symmetric(rng, limit);
  for (int o = 0; o < outputs_; ++o) params_[weights + o] = 0.0f;
}

void Dense::forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const {
  const int n = x.n();
  const float* w = params_.data();
  // Bias (one per output column) and ReLU ride in the GEMM's final write of y.
  Epilogue epilogue;
  epilogue.col_bias = w + static_cast<std::size_t>(outputs_) * inputs_;
  epilogue.activation = relu_ ? Activation::kRelu : Activation::kNone;
  gemm(ctx.compute, Trans::kNo, Trans::kYes, n, outputs_, inputs_, 1.0f, x.data(), inputs_, w,
       inputs_, 0.0f, y.data(), outputs_, epilogue);
}

void Dense::backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy_in,
                     Tensor* dx) const {
  float* scratch = ctx.scratch;
  const int n = x.n();
  // Through the fused ReLU: dY · [y > 0] (y is the rectified output).
  const float* dy = dy_in.data();
  if (relu_) {
    const std::size_t total = static_cast<std::size_t>(n) * outputs_;
    const float* yv = y.data();
    for (std::size_t i = 0; i < total; ++i) scratch[i] = detail::keep_where_positive(dy[i], yv[i]);
    dy = scratch;
  }
  float* dw = ctx.grads.data();
  float* db = dw + static_cast<std::size_t>(outputs_) * inputs_;
  // dW = dyᵀ · x   (outputs × inputs)
  gemm(ctx.compute, Trans::kYes, Trans::kNo, outputs_, inputs_, n, 1.0f, dy, outputs_, x.data(),
       inputs_, 0.0f, dw, inputs_);
  for (int o = 0; o < outputs_; ++o) db[o] = 0.0f;
  for (int s = 0; s < n; ++s) {
    const float* row = dy + static_cast<std::size_t>(s) * outputs_;
    for (int o = 0; o < outputs_; ++o) db[o] += row[o];
  }
  // dx = dy · W   (n × inputs)
  if (dx != nullptr) {
    gemm(ctx.compute, Trans::kNo, Trans::kNo, n, inputs_, outputs_, 1.0f, dy, outputs_,
         params_.data(), inputs_, 0.0f, dx->data(), inputs_);
  }
}

}  // namespace alvinn::nets
