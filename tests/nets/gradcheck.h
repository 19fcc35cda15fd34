#pragma once
// Finite-difference gradient check of one layer: L = Σ r ⊙ y for a fixed random r, so
// dL/dy = r; analytic dL/dx and dL/dparams from backward are compared with central
// differences (tolerances in tests/nets/tolerances.h).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "nets/layer.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets::testing {

inline double weighted_sum(StandaloneLayer& layer, const Tensor& x, const Tensor& r, Tensor& y) {
  layer.forward(x, y);
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) s += static_cast<double>(r.data()[i]) * y.data()[i];
  return s;
}

inline void expect_fd_close(double analytic, double numeric, const std::string& what) {
  const double denom = std::max(1e-2, std::abs(analytic) + std::abs(numeric));
  EXPECT_LE(std::abs(analytic - numeric) / denom, kFdRelTol)
      << what << ": analytic " << analytic << " numeric " << numeric;
}

// Checks every input and parameter gradient of `layer` (params already bound and set) on
// input x, run on cx. Inputs whose perturbation crosses a kink (ReLU at 0) are the caller's
// job to avoid (keep |x| away from 0 by more than kFdStep).
inline void check_layer_gradients(Layer& layer_under_test, Tensor x, const std::string& name,
                                  const Compute& cx = Compute()) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int n = x.n();
  Tensor y(n, layer_under_test.output_shape()), r(n, layer_under_test.output_shape()),
      dx(n, x.shape());
  for (auto& v : r.span()) v = u(rng);
  StandaloneLayer layer(layer_under_test, n, cx);
  layer.forward(x, y);
  layer.backward(x, y, r, &dx);
  const std::vector<float> grads(layer.grads().begin(), layer.grads().end());
  const float h = kFdStep;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const float keep = x.data()[i];
    x.data()[i] = keep + h;
    const double plus = weighted_sum(layer, x, r, y);
    x.data()[i] = keep - h;
    const double minus = weighted_sum(layer, x, r, y);
    x.data()[i] = keep;
    expect_fd_close(dx.data()[i], (plus - minus) / (2.0 * h),
                    name + " dx[" + std::to_string(i) + "]");
  }
  auto params = layer_under_test.params();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const float keep = params[i];
    params[i] = keep + h;
    const double plus = weighted_sum(layer, x, r, y);
    params[i] = keep - h;
    const double minus = weighted_sum(layer, x, r, y);
    params[i] = keep;
    expect_fd_close(grads[i], (plus - minus) / (2.0 * h),
                    name + " dparam[" + std::to_string(i) + "]");
  }
}

}  // namespace alvinn::nets::testing
