#pragma once
// The steering-bin layout, one type for what a network outputs (nets/bins.h encodes and
// decodes it) and what an episode file says its labels were made with: a recorded label and
// a trained output mean the same bins. N bins span curvature [−κmax, +κmax] [1/m], positive
// = left, bin 0 the hardest right turn.
//
// Spacing. Bin i sits at the bin coordinate t = 2i/(N−1) − 1 ∈ [−1, 1], and a curvature κ
// has the continuous bin position p = (t(κ) + 1)·(N−1)/2 with
//   uniform (warp knee c = 0):  t(κ) = κ / κmax            (bins equally spaced: the default)
//   warped  (knee c > 0):       t(κ) = asinh(κ/c) / asinh(κmax/c)
// and the inverse κ(t) = c·sinh(t·asinh(κmax/c)). The warp is monotone and odd; bins are
// about uniform (width ≈ 2·c·asinh(κmax/c)/(N−1)) for |κ| ≲ c and grow in proportion to |κ|
// beyond it (logarithmic spacing), so one layout resolves straight driving finely and still
// reaches junction turns. Targets (the Gaussian hump) and decoding both work in p, where a
// hump is a Gaussian of σ bins whatever the warp; only p ↔ κ goes through the warp.
//
// Why the default values: the built-in tracks need |κ| ≤ ~0.017 1/m when centred (boulevard's
// 60 m corners; the oval's 80 m half circles 0.012) and the expert's corrections from an offset
// pose reach ~0.05. With κmax = 0.1 the 30 bins were 0.0069 1/m wide, so every centred
// label of every track fell within ±2 bins of straight ahead and "within one bin" was
// 100 % from the first epoch: the loss hardly resolved steering. κmax = 0.03 (a 33 m
// radius) keeps 30 bins over the range the roads use (0.0021 1/m per bin, ~0.3° of
// steering at a 2.7 m wheelbase); stronger corrections clamp at the outer bins.
//
// Junctions (turns down to an 8 m radius, κ = 0.125 1/m) clamp into the last bin of that
// layout. junction_bin_layout() covers them: 40 bins to ±0.125 1/m with the warp knee at
// 0.0125 1/m: 0.00192 1/m per bin at straight ahead (finer than the default's 0.00207), but
// coarser beyond |κ| ≈ 0.005: 0.0025 at 0.01, 0.0032 at 0.017 (boulevard's corners), 0.0050 at
// 0.03, 0.019 at 0.125 (tests/nets/bins_test.cpp prints the table and the round-trip decode
// error over the range).

#include <optional>
#include <string_view>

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
  // Knee c of the asinh warp [1/m] (see the header comment); 0 = uniform spacing.
  float warp_knee_per_m = 0.0f;

  // True when the bins are equally spaced (no warp).
  bool uniform() const { return warp_knee_per_m == 0.0f; }
  // Bin width at straight ahead [1/m per bin]; the only width of a uniform layout.
  float spacing_per_m() const;
  // Bin width at a curvature [1/m per bin] (dκ/dp there; κ clamped to the range).
  float width_at_per_m(float curvature_per_m) const;
  // Centre of bin i [1/m].
  float centre_per_m(int i) const { return curvature_at(static_cast<float>(i)); }
  // Continuous bin position of a curvature (0 at bin 0; not clamped).
  float position(float curvature_per_m) const;
  // Curvature [1/m] at a continuous bin position (inverse of position; not clamped).
  float curvature_at(float position) const;
  // True when two curvatures [1/m] lie more than one bin apart (in the bin position; for a
  // uniform layout |a − b| > spacing, as before the warp).
  bool more_than_a_bin_apart(double a_per_m, double b_per_m) const;
  // Nearest bin of a curvature, clamped to [0, count − 1].
  int nearest_bin(float curvature_per_m) const;
  // True when 2 ≤ count ≤ kMaxBins, κmax > 0, σ > 0 and the knee ≥ 0 (all finite).
  bool valid() const;
  bool operator==(const BinLayout&) const = default;
};

// The layout for junction turns: 40 bins to ±0.125 1/m (8 m radius), warp knee 0.0125 1/m,
// σ = √5 bins (see the header comment).
BinLayout junction_bin_layout();

// The layout for the tightest turns a car can drive: 46 bins to ±0.2 1/m (5 m radius, the
// vehicle's limit, drive/episodes/vehicle.h), warp knee 0.0125 1/m, σ = √5 bins. The
// junction layout stops at an 8 m radius, but the planned path turns down to 7 m (right turns
// at small junctions; route_path.cpp's kMinTurnRadiusM) and the expert's labels there reach
// 0.15 1/m and more: a learner on the junction bins cannot steer that hard and leaves such a
// turn on its outside (README "Steering bins for junction turns"). Six bins more keep the
// junction layout's widths within 0.3 % everywhere inside ±0.125 (0.00193 1/m per bin at
// straight ahead, finer than the default's 0.00207).
BinLayout turns_bin_layout();

// A named layout: "default" (BinLayout{}), "junction" (junction_bin_layout()) or "turns"
// (turns_bin_layout()); nullopt for any other name.
std::optional<BinLayout> bin_layout_named(std::string_view name);

// "default", "junction", "turns", or "" for a layout that is none of them.
const char* bin_layout_name(const BinLayout& layout);

}  // namespace alvinn
