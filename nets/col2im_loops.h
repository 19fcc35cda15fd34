#pragma once
// Internal to nets/: the loop of col2im_pixel_major_to_pixel_major (nets/im2col.h), written
// once for the portable path (nets/im2col.cpp) and the AVX-512 one, which differ only in how
// one tap's run of channels is added. Internal linkage: each source instantiates its own.

#include <cstddef>

#include "nets/im2col.h"

namespace alvinn::nets {
namespace {

// add(dst, src, c) performs dst[0:c] += src[0:c] elementwise.
template <class AddChannels>
void col2im_pixel_major_to_pixel_major_loop(const ConvGeometry& g, int batch, const float* rows,
                                            float* input_grad, AddChannels add) {
  const int oh = g.out_h(), ow = g.out_w(), c = g.in_c;
  const std::size_t k = g.col_rows();
  const std::size_t sample = static_cast<std::size_t>(g.in_h) * g.in_w * c;
  const std::size_t sample_rows = static_cast<std::size_t>(oh) * ow * k;
  // Taps in decreasing order outside, pixels in increasing order inside: an input element
  // still receives its terms in increasing output row, then column (a larger output row
  // reaches it through a smaller kernel row), and consecutive adds go to different
  // elements (re-reading an element right after storing it waits for the store).
  for (int n = 0; n < batch; ++n) {
    float* dx = input_grad + n * sample;
    const float* sr = rows + n * sample_rows;
    for (std::size_t e = 0; e < sample; ++e) dx[e] = 0.0f;
    for (int i = g.kernel_h - 1; i >= 0; --i) {
      for (int j = g.kernel_w - 1; j >= 0; --j) {
        const float* tap = sr + static_cast<std::size_t>(i * g.kernel_w + j) * c;
        for (int y = 0; y < oh; ++y) {
          const int iy = y * g.stride_h - g.pad_h + i;
          if (iy < 0 || iy >= g.in_h) continue;
          for (int x = 0; x < ow; ++x) {
            const int ix = x * g.stride_w - g.pad_w + j;
            if (ix < 0 || ix >= g.in_w) continue;
            add(dx + (static_cast<std::size_t>(iy) * g.in_w + ix) * c,
                tap + (static_cast<std::size_t>(y) * ow + x) * k, c);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace alvinn::nets
