#pragma once
// A synthetic "road" task: 30×32 grayscale frames of a bright road on dark grass, seen in
// perspective (wide at the bottom, narrow at the top), whose slant across the image sets
// the curvature label. A random lateral offset, brightness, road width and pixel noise
// make the task need the slant (not one pixel) — it is learnable to within a bin by
// ALVINN's 5-hidden-unit MLP and by the CNN. Used by the tests and `alvinn train --demo`.

#include <cstdint>

#include "nets/bins.h"
#include "nets/training_set.h"

namespace alvinn::nets {

// Parameters of the generator (pixel values 0..255).
struct SyntheticRoadConfig {
  int height = 30;  // [rows]
  int width = 32;   // [columns]
  // Labels are uniform in [−κmax, κmax] [1/m]; by default the bins' range (the frames do not
  // depend on it: bend_px is the slant at κmax).
  float kappa_max_per_m = static_cast<float>(kDefaultKappaMaxPerM);
  float bend_px = 12.0f;       // road-centre shift at the top row for κ = κmax [px]
  float max_offset_px = 3.0f;  // uniform lateral offset of the whole road [px]
  float noise = 6.0f;          // standard deviation of the pixel noise [gray levels]
};

// Renders one frame (height × width bytes, row 0 at the top) for a curvature [1/m]
// (positive = left: the road leans to the left, towards column 0, at the top) and a
// lateral offset [px]; noise is drawn from rng.
void render_synthetic_road(const SyntheticRoadConfig& config, float curvature_per_m,
                           float offset_px, std::uint64_t& rng_state, std::uint8_t* frame);

// count samples with labels uniform over the range, all drawn from seed.
InMemoryTrainingSet make_synthetic_road(const SyntheticRoadConfig& config, int count,
                                        std::uint64_t seed);

}  // namespace alvinn::nets
