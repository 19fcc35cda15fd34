#pragma once
// Steering bins (ALVINN): N output units spanning curvature [−κmax, +κmax] [1/m],
// positive = left. Bin i has centre −κmax + i·2κmax/(N−1): bin 0 is the hardest right
// turn, bin N−1 the hardest left, the middle is straight ahead.
//
// The defaults (30 bins, κmax = 0.03 1/m, σ = √5 bins) live in common/steering_bins.h,
// which says why; tighter roads (urban corners, roundabouts at ~10 m radius) need a layout
// with a larger κmax. Larger curvatures clamp to the outer bins.

#include <span>

#include "common/steering_bins.h"

namespace alvinn::nets {

// How a bin output is turned into one curvature.
enum class BinDecode {
  kArgmax,        // centre of the strongest bin (error up to half a bin)
  kCentreOfMass,  // centre of mass in a window of ±window bins around the peak
  kGaussianFit,   // least-squares fit of a Gaussian (parabola on log outputs, ALVINN 1992)
};

// Most bins a layout may have (decoders keep one row of probabilities on the stack).
inline constexpr int kMaxBins = 256;

// Layout of the bins and width of the training hump.
struct BinLayout {
  int count = kDefaultBinCount;  // number of bins, ≥ 2
  // Curvature of the outer bin centres [1/m], > 0.
  float kappa_max_per_m = static_cast<float>(kDefaultKappaMaxPerM);
  // Width of the Gaussian target hump [bins]; ALVINN's exp(−d²/10) is σ = √5 ≈ 2.236.
  float sigma_bins = static_cast<float>(kDefaultBinSigma);
  // Bin spacing [1/m per bin].
  float spacing_per_m() const { return 2.0f * kappa_max_per_m / (count - 1); }
  // Centre of bin i [1/m].
  float centre_per_m(int i) const { return -kappa_max_per_m + i * spacing_per_m(); }
  // Continuous bin coordinate of a curvature (0 at bin 0; not clamped).
  float position(float curvature_per_m) const {
    return (curvature_per_m + kappa_max_per_m) / spacing_per_m();
  }
  // Nearest bin of a curvature, clamped to [0, count − 1].
  int nearest_bin(float curvature_per_m) const;
  // True when 2 ≤ count ≤ kMaxBins, κmax > 0 and σ > 0 (all finite).
  bool valid() const;
  bool operator==(const BinLayout&) const = default;
};

// Writes the normalised Gaussian hump (sums to 1) centred on the curvature (clamped to
// the range) into out[0..count).
void encode_bins(const BinLayout& layout, float curvature_per_m, std::span<float> out);

// Decodes activations (probabilities or any positive hump; use softmax of logits) into a
// curvature [1/m] within [−κmax, κmax]. kGaussianFit falls back to kCentreOfMass when
// the peak is not a hump (fitted parabola opens upwards).
float decode_bins(const BinLayout& layout, std::span<const float> activations,
                  BinDecode method = BinDecode::kGaussianFit);

// The decoder used when none is given: the most accurate in the round-trip test
// (tests/nets/bins_test.cpp; see the report in that file).
inline constexpr BinDecode kDefaultBinDecode = BinDecode::kGaussianFit;

// Softmax of logits[0..k) into probs[0..k) (shifted by the maximum; no allocation).
void softmax(std::span<const float> logits, std::span<float> probs);

}  // namespace alvinn::nets
