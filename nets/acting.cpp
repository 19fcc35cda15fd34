#include "nets/acting.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "nets/losses.h"

namespace alvinn::nets {

const char* head_name(HeadKind kind) {
  switch (kind) {
    case HeadKind::kBins:
      return "bins";
    case HeadKind::kRegression:
      return "regression";
    case HeadKind::kGaussian:
      return "gaussian";
  }
  return "?";
}

int head_outputs(HeadKind kind, const BinLayout& layout) {
  switch (kind) {
    case HeadKind::kBins:
      return layout.count;
    case HeadKind::kRegression:
      return 1;
    case HeadKind::kGaussian:
      return 2;
  }
  return 0;
}

float decode_curvature(HeadKind kind, const BinLayout& layout, std::span<const float> output,
                       BinDecode method) {
  ALVINN_CHECK(static_cast<int>(output.size()) == head_outputs(kind, layout));
  if (kind == HeadKind::kBins) {
    // Decoders work on a positive hump: the softmax of the logits, computed in place on
    // the stack for the usual sizes.
    float probs_stack[kMaxBins];
    ALVINN_CHECK(layout.count <= kMaxBins);
    std::span<float> probs(probs_stack, output.size());
    softmax(output, probs);
    return decode_bins(layout, probs, method);
  }
  return std::clamp(output[0] * layout.kappa_max_per_m, -layout.kappa_max_per_m,
                    layout.kappa_max_per_m);
}

double SteeringSampler::uniform() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

int SteeringSampler::sample_bin(std::span<const float> logits) {
  const float zmax = *std::max_element(logits.begin(), logits.end());
  double sum = 0.0;
  for (float z : logits) sum += std::exp(static_cast<double>(z - zmax));
  const double u = uniform() * sum;
  double acc = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    acc += std::exp(static_cast<double>(logits[i] - zmax));
    if (u < acc) return static_cast<int>(i);
  }
  return static_cast<int>(logits.size()) - 1;
}

float SteeringSampler::sample(HeadKind kind, const BinLayout& layout,
                              std::span<const float> output) {
  ALVINN_CHECK(static_cast<int>(output.size()) == head_outputs(kind, layout));
  switch (kind) {
    case HeadKind::kBins:
      return layout.centre_per_m(sample_bin(output));
    case HeadKind::kRegression:
      return decode_curvature(kind, layout, output);
    case HeadKind::kGaussian: {
      // Box–Muller from two raw uniforms (portable, unlike std::normal_distribution).
      const double u1 = 1.0 - uniform(), u2 = uniform();
      const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
      const double logvar = std::clamp(output[1], -kMaxLogVar, kMaxLogVar);
      const double value = output[0] + std::exp(0.5 * logvar) * z;
      return std::clamp(static_cast<float>(value * layout.kappa_max_per_m), -layout.kappa_max_per_m,
                        layout.kappa_max_per_m);
    }
  }
  return 0.0f;
}

}  // namespace alvinn::nets
