#include "nets/training_set.h"

#include <algorithm>
#include <cstring>

#include "common/error.h"

namespace alvinn::nets {

void TrainingSet::fill_conditions(std::span<const std::size_t> indices,
                                  std::int32_t* categories) const {
  std::fill(categories, categories + indices.size(), 0);
}

void default_unknown_categories(std::int32_t* categories, int n, int k) {
  for (int i = 0; i < n; ++i)
    if (categories[i] < 0 || categories[i] >= k) categories[i] = 0;
}

void InMemoryTrainingSet::add(const std::uint8_t* frame, float curvature_per_m, float weight,
                              std::int32_t category) {
  frames_.insert(frames_.end(), frame, frame + shape_.size());
  curvature_.push_back(curvature_per_m);
  weight_.push_back(weight);
  category_.push_back(category);
}

void InMemoryTrainingSet::fill_conditions(std::span<const std::size_t> indices,
                                          std::int32_t* categories) const {
  for (std::size_t i = 0; i < indices.size(); ++i) {
    ALVINN_CHECK(indices[i] < size());
    categories[i] = category_[indices[i]];
  }
}

void InMemoryTrainingSet::fill(std::span<const std::size_t> indices, std::uint8_t* frames,
                               float* curvature_per_m, float* weights) const {
  const std::size_t bytes = shape_.size();
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const std::size_t j = indices[i];
    ALVINN_CHECK(j < size());
    std::memcpy(frames + i * bytes, frames_.data() + j * bytes, bytes);
    curvature_per_m[i] = curvature_[j];
    weights[i] = weight_[j];
  }
}

SubsetTrainingSet::SubsetTrainingSet(const TrainingSet& base, std::vector<std::size_t> indices)
    : base_(base), indices_(std::move(indices)) {
  for (std::size_t i : indices_) ALVINN_CHECK(i < base_.size());
}

void SubsetTrainingSet::fill(std::span<const std::size_t> indices, std::uint8_t* frames,
                             float* curvature_per_m, float* weights) const {
  constexpr std::size_t kChunk = 256;
  std::size_t mapped[kChunk];
  const std::size_t bytes = base_.frame_shape().size();
  for (std::size_t start = 0; start < indices.size(); start += kChunk) {
    const std::size_t n = std::min(kChunk, indices.size() - start);
    for (std::size_t i = 0; i < n; ++i) {
      ALVINN_CHECK(indices[start + i] < indices_.size());
      mapped[i] = indices_[indices[start + i]];
    }
    base_.fill(std::span<const std::size_t>(mapped, n), frames + start * bytes,
               curvature_per_m + start, weights + start);
  }
}

void SubsetTrainingSet::fill_conditions(std::span<const std::size_t> indices,
                                        std::int32_t* categories) const {
  constexpr std::size_t kChunk = 256;
  std::size_t mapped[kChunk];
  for (std::size_t start = 0; start < indices.size(); start += kChunk) {
    const std::size_t n = std::min(kChunk, indices.size() - start);
    for (std::size_t i = 0; i < n; ++i) {
      ALVINN_CHECK(indices[start + i] < indices_.size());
      mapped[i] = indices_[indices[start + i]];
    }
    base_.fill_conditions(std::span<const std::size_t>(mapped, n), categories + start);
  }
}

}  // namespace alvinn::nets
