#pragma once
// Acting: turning one network output row into a steering curvature, either
// deterministically (decode) or by sampling the output distribution (seeded).
//
// Heads: kBins — `count` logits over steering bins (softmax = the distribution);
// kRegression — 1 output, the curvature in units of κmax (so ±1 is the range);
// kGaussian — 2 outputs (μ, log σ²) of a Gaussian over curvature in units of κmax.

#include <cstdint>
#include <random>
#include <span>

#include "nets/bins.h"

namespace alvinn::nets {

// What the network's outputs mean and which loss trains them.
enum class HeadKind : std::uint32_t { kBins = 0, kRegression = 1, kGaussian = 2 };

// "bins", "regression", "gaussian".
const char* head_name(HeadKind kind);

// Number of network outputs the head needs (bins: layout.count; 1; 2).
int head_outputs(HeadKind kind, const BinLayout& layout);

// The deterministic curvature [1/m] of one output row: decoded bins, the regression value
// or the Gaussian mean; clamped to [−κmax, κmax].
float decode_curvature(HeadKind kind, const BinLayout& layout, std::span<const float> output,
                       BinDecode method = kDefaultBinDecode);

// Draws curvatures from the output distribution with its own seeded generator; same seed
// and same outputs → same draws. Not thread-safe (one sampler per policy).
class SteeringSampler {
 public:
  explicit SteeringSampler(std::uint64_t seed) : rng_(seed) {}
  // Bins: a bin drawn from softmax(logits), returned as its centre [1/m]. Regression: the
  // value (no distribution). Gaussian: μ + σ·z, clamped to the range. No allocation.
  float sample(HeadKind kind, const BinLayout& layout, std::span<const float> output);
  // Index of a bin drawn from softmax(logits).
  int sample_bin(std::span<const float> logits);

 private:
  // Uniform double in [0, 1) from 53 raw bits (identical on every standard library).
  double uniform();
  std::mt19937_64 rng_;
};

}  // namespace alvinn::nets
