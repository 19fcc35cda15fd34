#pragma once
// The bridge from recorded datasets to the trainer: a datasets::SampleSet (frames HWC
// uint8 with expert labels and weights) seen as a nets::TrainingSet (frames CHW).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "datasets/training_data.h"
#include "nets/training_set.h"

namespace alvinn::drive {

// Owns a SampleSet and serves it to nets::train. fill() reorders interleaved channels into
// planes for multi-channel frames and allocates nothing.
class SampleSetTrainingSet final : public nets::TrainingSet {
 public:
  explicit SampleSetTrainingSet(datasets::SampleSet set);
  std::size_t size() const override { return set_.size(); }
  nets::SampleShape frame_shape() const override;
  void fill(std::span<const std::size_t> indices, std::uint8_t* frames, float* curvature_per_m,
            float* weights) const override;
  // The samples' route commands (datasets::kCommand*) as the conditioning categories.
  void fill_conditions(std::span<const std::size_t> indices,
                       std::int32_t* categories) const override;
  const datasets::SampleSet& samples() const { return set_; }

 private:
  datasets::SampleSet set_;
};

// Training and validation sets of some dataset folders, split by episode.
struct DatasetTrainingInput {
  std::unique_ptr<SampleSetTrainingSet> train, validation;  // validation may be empty (size 0)
  BinLayout bins;  // the layout the labels were made with
  std::size_t episodes = 0;
  std::string description;  // "N frames of E episodes from D folder(s)"
};

// Loads the counted episodes of `dirs` (datasets::load_training_data; throws alvinn::Error
// naming a corrupt, foreign or mismatching file) and wraps both splits.
DatasetTrainingInput load_dataset_training_input(const std::vector<std::filesystem::path>& dirs,
                                                 const datasets::TrainingOptions& options);

}  // namespace alvinn::drive
