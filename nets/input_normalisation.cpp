#include "nets/input_normalisation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/error.h"

namespace alvinn::nets {

void fit_pixel_normalisation(const TrainingSet& set, InputSpec& spec, float min_std) {
  ALVINN_CHECK(min_std > 0.0f);
  if (set.frame_shape() != spec.shape()) {
    throw Error("input normalisation", "frames are " + set.frame_shape().str() +
                                           " but the input takes " + spec.shape().str());
  }
  if (set.size() == 0) throw Error("input normalisation", "no samples to fit on");
  const auto per = static_cast<std::size_t>(spec.shape().size());
  constexpr std::size_t kBatch = 256;
  std::vector<std::uint8_t> frames(kBatch * per);
  std::vector<float> curvature(kBatch), weights(kBatch);
  std::vector<std::size_t> idx(kBatch);
  // Sums in double: 1e5 frames of 255² stay far inside double's exact range.
  std::vector<double> sum(per, 0.0), sum_sq(per, 0.0);
  for (std::size_t start = 0; start < set.size(); start += kBatch) {
    const std::size_t n = std::min(kBatch, set.size() - start);
    std::iota(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n), start);
    set.fill(std::span<const std::size_t>(idx.data(), n), frames.data(), curvature.data(),
             weights.data());
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint8_t* f = frames.data() + s * per;
      for (std::size_t j = 0; j < per; ++j) {
        sum[j] += f[j];
        sum_sq[j] += double(f[j]) * f[j];
      }
    }
  }
  const double count = static_cast<double>(set.size());
  spec.pixel_mean.resize(per);
  spec.pixel_scale.resize(per);
  for (std::size_t j = 0; j < per; ++j) {
    const double mean = sum[j] / count;
    const double var = std::max(0.0, sum_sq[j] / count - mean * mean);
    spec.pixel_mean[j] = static_cast<float>(mean);
    spec.pixel_scale[j] = static_cast<float>(1.0 / std::max<double>(std::sqrt(var), min_std));
  }
}

}  // namespace alvinn::nets
