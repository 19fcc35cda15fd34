#pragma once
// Numerical tolerances of the nets tests, in one place.

namespace alvinn::nets::testing {

// Float32 GEMM result vs. a double-precision reference: |a − b| ≤ abs + rel·|b|.
inline constexpr double kGemmAbsTol = 1e-4;
inline constexpr double kGemmRelTol = 1e-4;
// Finite-difference step (on float inputs, evaluated in float) and the allowed
// relative error |analytic − numeric| / max(1e-2, |analytic| + |numeric|).
inline constexpr float kFdStep = 1e-2f;
inline constexpr double kFdRelTol = 2e-2;

}  // namespace alvinn::nets::testing
