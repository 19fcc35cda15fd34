#include "common/steering_bins.h"

#include <algorithm>
#include <cmath>

namespace alvinn {

int BinLayout::nearest_bin(float curvature_per_m) const {
  const float p = std::round(position(curvature_per_m));
  return static_cast<int>(std::clamp(p, 0.0f, static_cast<float>(count - 1)));
}

bool BinLayout::valid() const {
  return count >= 2 && count <= kMaxBins && std::isfinite(kappa_max_per_m) && kappa_max_per_m > 0 &&
         std::isfinite(sigma_bins) && sigma_bins > 0;
}

}  // namespace alvinn
