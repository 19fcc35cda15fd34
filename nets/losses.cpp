#include "nets/losses.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace alvinn::nets {

double softmax_cross_entropy(const Tensor& logits, const float* targets, Tensor* grad,
                             const float* weights, int divide_by) {
  const int n = logits.n();
  ALVINN_CHECK(divide_by >= 0);
  const double denom = divide_by > 0 ? divide_by : n;  // of the mean
  const int k = logits.sample_size();
  ALVINN_CHECK(n >= 1);
  double total = 0.0;
  for (int s = 0; s < n; ++s) {
    const float* z = logits.sample(s);
    const float* t = targets + static_cast<std::size_t>(s) * k;
    float zmax = z[0];
    for (int i = 1; i < k; ++i) zmax = std::max(zmax, z[i]);
    double sum = 0.0;
    for (int i = 0; i < k; ++i) sum += std::exp(static_cast<double>(z[i] - zmax));
    const double lse = zmax + std::log(sum);
    double loss = 0.0;
    for (int i = 0; i < k; ++i) {
      if (t[i] != 0.0f) loss -= t[i] * (z[i] - lse);
    }
    const double w = weights != nullptr ? weights[s] : 1.0;
    total += w * loss;
    if (grad != nullptr) {
      float* g = grad->sample(s);
      for (int i = 0; i < k; ++i) {
        g[i] = static_cast<float>(w * (std::exp(z[i] - lse) - t[i]) / denom);
      }
    }
  }
  return total / denom;
}

double mean_squared_error(const Tensor& outputs, const float* targets, Tensor* grad,
                          const float* weights, int divide_by) {
  const int n = outputs.n();
  ALVINN_CHECK(divide_by >= 0);
  const double denom = divide_by > 0 ? divide_by : n;  // of the mean
  const int k = outputs.sample_size();
  ALVINN_CHECK(n >= 1);
  double total = 0.0;
  for (int s = 0; s < n; ++s) {
    const float* y = outputs.sample(s);
    const float* t = targets + static_cast<std::size_t>(s) * k;
    const double w = weights != nullptr ? weights[s] : 1.0;
    for (int i = 0; i < k; ++i) {
      const double d = static_cast<double>(y[i]) - t[i];
      total += w * d * d;
      if (grad != nullptr) grad->sample(s)[i] = static_cast<float>(w * 2.0 * d / denom);
    }
  }
  return total / denom;
}

double gaussian_nll(const Tensor& outputs, const float* targets, Tensor* grad, const float* weights,
                    int divide_by) {
  const int n = outputs.n();
  ALVINN_CHECK(divide_by >= 0);
  const double denom = divide_by > 0 ? divide_by : n;  // of the mean
  ALVINN_CHECK(n >= 1 && outputs.sample_size() == 2);
  const double half_log_2pi = 0.5 * std::log(2.0 * std::numbers::pi);
  double total = 0.0;
  for (int s = 0; s < n; ++s) {
    const float* y = outputs.sample(s);
    const double mu = y[0];
    const bool clamped = std::abs(y[1]) > kMaxLogVar;
    const double logvar = std::clamp(y[1], -kMaxLogVar, kMaxLogVar);
    const double inv_var = std::exp(-logvar);
    const double d = targets[s] - mu;
    const double w = weights != nullptr ? weights[s] : 1.0;
    total += w * (0.5 * (logvar + d * d * inv_var) + half_log_2pi);
    if (grad != nullptr) {
      float* g = grad->sample(s);
      g[0] = static_cast<float>(-w * d * inv_var / denom);
      g[1] = clamped ? 0.0f : static_cast<float>(w * 0.5 * (1.0 - d * d * inv_var) / denom);
    }
  }
  return total / denom;
}

}  // namespace alvinn::nets
