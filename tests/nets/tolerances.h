#pragma once
// Numerical tolerances of the nets tests, in one place. They hold for every backend (each
// sums in its own order; none is exact).

namespace alvinn::nets::testing {

// Float32 GEMM result vs. a double-precision reference: |a − b| ≤ abs + rel·|b|.
inline constexpr double kGemmAbsTol = 1e-4;
inline constexpr double kGemmRelTol = 1e-4;
// Float32 product vs. a double-precision reference, relative to Σ|terms| of the element:
// float rounding grows with that sum; 1e-5 of it is ~80 ulps of headroom per term at these
// depths and still fails on any wrong index or missed term.
inline constexpr double kProductRelTol = 1e-5;
// <im2col(x), c> vs <x, col2im(c)> in double over a few hundred float terms.
inline constexpr double kAdjointTol = 1e-3;
// Two col2im variants that sum an input pixel's terms in different orders.
inline constexpr double kSumOrderTol = 1e-5;
// One sample of a network alone vs. the same sample in a batch (another GEMM shape, so
// possibly another summation order), per output logit.
inline constexpr double kBatchVsSingleTol = 1e-4;
// Finite-difference step (on float inputs, evaluated in float) and the allowed
// relative error |analytic − numeric| / max(1e-2, |analytic| + |numeric|).
inline constexpr float kFdStep = 1e-2f;
inline constexpr double kFdRelTol = 2e-2;
// An exported ONNX graph run by OpenCV's DNN module vs. alvinn's forward, per output
// (issue 17's bound; both in float32, different summation orders).
inline constexpr double kOnnxForwardTol = 1e-5;

}  // namespace alvinn::nets::testing
