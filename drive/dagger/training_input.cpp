#include "drive/dagger/training_input.h"

#include <cstring>

#include "common/error.h"

namespace alvinn::drive {

SampleSetTrainingSet::SampleSetTrainingSet(datasets::SampleSet set) : set_(std::move(set)) {
  ALVINN_CHECK(set_.frames.size() == set_.size() * set_.frame_bytes());
  ALVINN_CHECK(set_.weight.empty() || set_.weight.size() == set_.size());
}

nets::SampleShape SampleSetTrainingSet::frame_shape() const {
  return {set_.channels, set_.rows, set_.cols};
}

void SampleSetTrainingSet::fill(std::span<const std::size_t> indices, std::uint8_t* frames,
                                float* curvature_per_m, float* weights) const {
  const std::size_t fb = set_.frame_bytes();
  const int c = set_.channels;
  const std::size_t hw = static_cast<std::size_t>(set_.rows) * set_.cols;
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const std::size_t k = indices[i];
    ALVINN_CHECK(k < set_.size());
    const std::uint8_t* src = set_.frame(k);
    std::uint8_t* dst = frames + i * fb;
    if (c == 1) {
      std::memcpy(dst, src, fb);
    } else {
      for (std::size_t p = 0; p < hw; ++p) {
        for (int ch = 0; ch < c; ++ch) dst[ch * hw + p] = src[p * c + ch];
      }
    }
    curvature_per_m[i] = static_cast<float>(set_.curvature_per_m[k]);
    weights[i] = set_.weight.empty() ? 1.0f : set_.weight[k];
  }
}

void SampleSetTrainingSet::fill_conditions(std::span<const std::size_t> indices,
                                           std::int32_t* categories) const {
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const std::size_t k = indices[i];
    ALVINN_CHECK(k < set_.size());
    categories[i] = set_.command.empty() ? 0 : set_.command[k];
  }
}

DatasetTrainingInput load_dataset_training_input(const std::vector<std::filesystem::path>& dirs,
                                                 const datasets::TrainingOptions& options) {
  if (dirs.empty()) throw Error("--data", "no dataset folder given");
  datasets::TrainingData d = datasets::load_training_data(dirs, options);
  if (d.train.size() == 0) {
    throw Error(dirs.front().string(), "the datasets hold no training samples");
  }
  DatasetTrainingInput in;
  in.bins = d.bins;
  in.episodes = d.episodes.size();
  in.description = std::to_string(d.train.size()) + " training + " +
                   std::to_string(d.validation.size()) + " validation frames of " +
                   std::to_string(d.episodes.size()) + " episodes from " +
                   std::to_string(dirs.size()) + " folder(s)";
  in.train = std::make_unique<SampleSetTrainingSet>(std::move(d.train));
  in.validation = std::make_unique<SampleSetTrainingSet>(std::move(d.validation));
  return in;
}

}  // namespace alvinn::drive
