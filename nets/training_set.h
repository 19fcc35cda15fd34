#pragma once
// TrainingSet: what the trainer reads samples from. nets knows nothing of files: the
// datasets module (HDF5 episodes) and the synthetic generator both implement this.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "nets/tensor.h"

namespace alvinn::nets {

// A finite set of labelled frames. Frames are uint8 CHW (channels × rows × columns, row
// 0 at the top); labels are curvatures [1/m] (positive = left) with a sample weight.
class TrainingSet {
 public:
  virtual ~TrainingSet() = default;
  // Number of samples.
  virtual std::size_t size() const = 0;
  // Shape of one frame.
  virtual SampleShape frame_shape() const = 0;
  // Copies samples indices[i] (each < size()) to frames + i·frame_shape().size(),
  // curvature_per_m[i] and weights[i] (1 when the set has no weights). Must not allocate.
  // The trainer calls it from several threads at once (each thread its shard of a batch,
  // into buffers of its own): it must only read the set's shared state.
  virtual void fill(std::span<const std::size_t> indices, std::uint8_t* frames,
                    float* curvature_per_m, float* weights) const = 0;
  // The conditioning category (nets/conditioning.h) of samples indices[i] into categories[i],
  // for models with a conditioning input. Same rules as fill(). The default: category 0 for
  // every sample (a set recorded without one).
  virtual void fill_conditions(std::span<const std::size_t> indices,
                               std::int32_t* categories) const;
};

// What the trainer does with the categories a set filled in: one the network does not have
// (outside 0..k-1, e.g. a category added after a model was made) becomes category 0, the
// default one (for the route commands: follow-lane).
void default_unknown_categories(std::int32_t* categories, int n, int k);

// Samples held in memory (the synthetic task; handy for adapters and tests).
class InMemoryTrainingSet final : public TrainingSet {
 public:
  explicit InMemoryTrainingSet(SampleShape shape) : shape_(shape) {}
  // Appends one frame (shape().size() bytes) with its label, weight and conditioning category.
  void add(const std::uint8_t* frame, float curvature_per_m, float weight = 1.0f,
           std::int32_t category = 0);
  std::size_t size() const override { return curvature_.size(); }
  SampleShape frame_shape() const override { return shape_; }
  void fill(std::span<const std::size_t> indices, std::uint8_t* frames, float* curvature_per_m,
            float* weights) const override;
  void fill_conditions(std::span<const std::size_t> indices,
                       std::int32_t* categories) const override;
  std::int32_t category(std::size_t i) const { return category_[i]; }
  const std::uint8_t* frame(std::size_t i) const {
    return frames_.data() + i * static_cast<std::size_t>(shape_.size());
  }
  float curvature_per_m(std::size_t i) const { return curvature_[i]; }

 private:
  SampleShape shape_;
  std::vector<std::uint8_t> frames_;
  std::vector<float> curvature_;
  std::vector<float> weight_;
  std::vector<std::int32_t> category_;
};

// A view of some samples of another set (e.g. a validation split); borrows `base`, which
// must outlive it.
class SubsetTrainingSet final : public TrainingSet {
 public:
  SubsetTrainingSet(const TrainingSet& base, std::vector<std::size_t> indices);
  std::size_t size() const override { return indices_.size(); }
  SampleShape frame_shape() const override { return base_.frame_shape(); }
  // Maps indices through the subset with a fixed-size stack buffer (no allocation).
  void fill(std::span<const std::size_t> indices, std::uint8_t* frames, float* curvature_per_m,
            float* weights) const override;
  void fill_conditions(std::span<const std::size_t> indices,
                       std::int32_t* categories) const override;

 private:
  const TrainingSet& base_;
  std::vector<std::size_t> indices_;
};

}  // namespace alvinn::nets
