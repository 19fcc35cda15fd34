#pragma once
// Saliency of a driving network: which pixels of a camera frame moved its steering
// decision, measured with forward passes only (the nets backward keeps no input gradient).
// - occlusion: a patch of the input's mean grey slides over the frame; a patch's score is
//   how much the output changed (total-variation distance of the bin distribution, or the
//   change of the decoded curvature for regression/Gaussian heads); a pixel's heat is the
//   mean score of the patches that cover it.
// - gradient: central differences, one pixel (all its channels) nudged up and down by
//   `delta` grey levels; the heat is the output change between the two, i.e. the size of
//   the output's derivative with respect to that pixel.
// Heat maps are normalised to [0, 1] by the frame's largest score (all 0 when nothing
// mattered). Deterministic: the same model and frame give the same heat, bit for bit.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "datasets/video_export.h"
#include "nets/model.h"

namespace alvinn::tools {

// How saliency is measured.
enum class SaliencyMethod { kOcclusion, kGradient };

// Parses "occlusion" or "gradient"; throws alvinn::Error naming `source` otherwise.
SaliencyMethod parse_saliency_method(const std::string& text, const std::string& source);

// Settings of a saliency measurement.
struct SaliencyOptions {
  SaliencyMethod method = SaliencyMethod::kOcclusion;
  int patch = 6;   // occlusion patch side [px], 1..min(rows, cols)
  int stride = 2;  // occlusion patch step [px], >= 1
  int delta = 16;  // gradient: pixel nudge [grey levels], 1..127
  int batch = 64;  // perturbed frames per forward pass
};

// Computes saliency maps of one model. Owns the model and a workspace sized once;
// compute() allocates nothing after construction. Not thread-safe.
class Saliency {
 public:
  // Takes `model`; `source` names it in errors. Throws alvinn::Error(source, problem) for
  // options that do not fit the model's input.
  Saliency(nets::Model model, std::string source, const SaliencyOptions& options = {});
  // Loads the model file (throws alvinn::Error naming it when missing or bad).
  explicit Saliency(const std::filesystem::path& model_file, const SaliencyOptions& options = {});
  ~Saliency();
  Saliency(Saliency&&) noexcept;

  // Fills `heat` (resized to rows x cols) for one frame in the episode layout (rows x cols
  // x channels, interleaved uint8). Throws alvinn::Error(source, problem) when the frame's
  // geometry differs from the model's input.
  void compute(const std::uint8_t* frame, int rows, int cols, int channels,
               std::vector<float>& heat);
  // The largest raw score of the last compute() (before normalisation), in [0, 1].
  float last_peak() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A datasets::SaliencyFn that computes the heat of each episode step with `saliency`
// (shared, so the function object stays copyable).
datasets::SaliencyFn saliency_function(std::shared_ptr<Saliency> saliency);

}  // namespace alvinn::tools
