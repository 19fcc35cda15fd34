#pragma once
// Model: a network together with everything needed to use it — the architecture text, the
// meaning of its outputs (head and bin layout) and the input spec (frame size and pixel
// normalisation). This is what a model file stores and what a policy drives with.

#include <cstdint>
#include <string>
#include <vector>

#include "nets/acting.h"
#include "nets/bins.h"
#include "nets/network.h"

namespace alvinn::nets {

// The frames a model takes: channels × height × width uint8 pixels (CHW order, row 0 at
// the top), normalised as (pixel − mean) · scale before the first layer; or, when the
// per-pixel vectors are set, pixel j as (pixel − pixel_mean[j]) · pixel_scale[j].
struct InputSpec {
  int channels = 1;
  int height = 30;
  int width = 32;
  float mean = 127.5f;          // [pixel value]
  float scale = 1.0f / 127.5f;  // [1 / pixel value]; default maps 0..255 to −1..1
  // Per-pixel standardisation (nets/input_normalisation.h): empty, or shape().size() values
  // each, CHW order; replaces mean and scale when set.
  std::vector<float> pixel_mean = {};   // [pixel value]
  std::vector<float> pixel_scale = {};  // [1 / pixel value]
  bool operator==(const InputSpec&) const = default;
  SampleShape shape() const { return {channels, height, width}; }
  // True when the per-pixel vectors are in use.
  bool per_pixel() const { return !pixel_mean.empty(); }
};

// A trained or trainable network with its meaning. Movable, not copyable (copy the
// weights with net.params()).
struct Model {
  std::string architecture;  // full description (built-ins expanded), see nets/arch.h
  HeadKind head = HeadKind::kBins;
  BinLayout bins;
  InputSpec input;
  Network net;
};

// Builds a model and initialises its weights from seed. Validates everything at once:
// bin layout, input spec, that the architecture's input is the input spec and its output
// count is what the head needs; throws alvinn::Error(source, all problems).
Model make_model(const std::string& architecture, HeadKind head, const BinLayout& bins,
                 const InputSpec& input, std::uint64_t seed, const std::string& source);

// Every problem of a (head, bins, input, network) combination; empty when consistent.
std::vector<std::string> model_problems(HeadKind head, const BinLayout& bins,
                                        const InputSpec& input, const Network& net);

// Writes n frames (CHW uint8, spec.shape() each) normalised into x (x.n() set to n;
// capacity ≥ n and shape = spec.shape(), checked). No allocation.
void normalise_frames(const InputSpec& spec, const std::uint8_t* frames, int n, Tensor& x);

}  // namespace alvinn::nets
