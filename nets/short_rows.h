#pragma once
// Internal to the backend sources: the geometries their im2col/col2im vector paths take,
// "short rows" (every layer of the driving CNN): an input row of ≤ 32 floats (two zmm or four
// ymm registers), an output row of ≤ 16 and a kernel row of ≤ 16 taps. One set of limits for
// both x86 backends. Internal linkage.

#include "nets/im2col.h"

namespace alvinn::nets {
namespace {

constexpr int kShortRowIn = 32;
constexpr int kShortRowOut = 16;
constexpr int kShortRowTaps = 16;

inline bool short_rows(const ConvGeometry& g) {
  return g.in_w <= kShortRowIn && g.out_w() <= kShortRowOut && g.kernel_w <= kShortRowTaps;
}

}  // namespace
}  // namespace alvinn::nets
