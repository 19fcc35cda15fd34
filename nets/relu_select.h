#pragma once
// Internal to nets/: the ReLU's select, x where keep > 0 and +0 elsewhere (also for NaN
// keep), without a branch. Written as a bit mask so that the compiler vectorises the loops
// over it for any instruction set, the baseline x86-64 of generic code included: as a
// conditional, GCC kept a compare-and-branch per element there, which the random signs of a
// gradient mispredict half the time (it was 70 % of a convolution's backward). The same
// values as `keep > 0 ? x : 0`, bit for bit.

#include <bit>
#include <cstdint>

namespace alvinn::nets::detail {

inline float keep_where_positive(float x, float keep) {
  const std::uint32_t mask = 0u - static_cast<std::uint32_t>(keep > 0.0f);
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(x) & mask);
}

}  // namespace alvinn::nets::detail
