#pragma once
// Steering bins (ALVINN): N output units spanning curvature [−κmax, +κmax] [1/m],
// positive = left (the layout, BinLayout, is in common/steering_bins.h): encoding a label
// as a Gaussian hump and decoding an output into a curvature.
//
// The defaults (30 bins, κmax = 0.03 1/m, σ = √5 bins, uniform) live in
// common/steering_bins.h, which says why; junction turns (down to an 8 m radius) need the
// warped junction_bin_layout() there. Larger curvatures clamp to the outer bins. Encoding and
// decoding work in the continuous bin position (BinLayout::position), so the hump is a
// Gaussian of σ bins and the sub-bin decoders are exact for warped layouts too.

#include <span>

#include "common/steering_bins.h"

namespace alvinn::nets {

// How a bin output is turned into one curvature.
enum class BinDecode {
  kArgmax,        // centre of the strongest bin (error up to half a bin)
  kCentreOfMass,  // centre of mass in a window of ±window bins around the peak
  kGaussianFit,   // least-squares fit of a Gaussian (parabola on log outputs, ALVINN 1992)
};

// The layout of the bins (common/steering_bins.h), shared with the datasets' episode files.
using BinLayout = alvinn::BinLayout;

// Writes the normalised Gaussian hump (sums to 1) centred on the bin position of the
// curvature (clamped to the range) into out[0..count).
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
