#pragma once
// The steering-bin layout, one type for what a network outputs (nets/bins.h encodes and
// decodes it) and what an episode file says its labels were made with: a recorded label and
// a trained output mean the same bins. N bins span curvature [−κmax, +κmax] [1/m], positive
// = left; bin i has centre −κmax + i·2κmax/(N−1) (bin 0 the hardest right turn).
//
// Why these values: the built-in tracks need |κ| ≤ ~0.017 1/m when centred (boulevard's 60 m
// corners; the oval's 80 m half circles 0.012) and the expert's corrections from an offset
// pose reach ~0.05. With κmax = 0.1 the 30 bins were 0.0069 1/m wide, so every centred
// label of every track fell within ±2 bins of straight ahead and "within one bin" was
// 100 % from the first epoch: the loss hardly resolved steering. κmax = 0.03 (a 33 m
// radius) keeps 30 bins over the range the roads use (0.0021 1/m per bin, ~0.3° of
// steering at a 2.7 m wheelbase); stronger corrections clamp at the outer bins.

namespace alvinn {

inline constexpr int kDefaultBinCount = 30;               // output units (ALVINN: 30)
inline constexpr double kDefaultKappaMaxPerM = 0.03;      // outer bin centres [1/m]
inline constexpr double kDefaultBinSigma = 2.2360679775;  // hump width [bins]: ALVINN's exp(−d²/10)

// Most bins a layout may have (decoders keep one row of probabilities on the stack).
inline constexpr int kMaxBins = 256;

// Layout of the bins and width of the training hump. Single precision, as model files
// store it; episode files store the same values as doubles.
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

}  // namespace alvinn
