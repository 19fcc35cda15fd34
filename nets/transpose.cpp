#include "nets/transpose.h"

#include "nets/backend.h"
#include "nets/compute.h"
#include "nets/relu_select.h"

namespace alvinn::nets {

void transpose(const Compute& cx, const float* src, std::ptrdiff_t lds, int rows, int cols,
               float* dst, std::ptrdiff_t ldd, const float* keep) {
  const detail::Backend& be = cx.backend();
  if (be.transpose != nullptr) {
    be.transpose(src, lds, rows, cols, dst, ldd, keep);
    return;
  }
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const float v = src[i * lds + j];
      dst[j * ldd + i] = keep == nullptr ? v : detail::keep_where_positive(v, keep[i * lds + j]);
    }
  }
}

}  // namespace alvinn::nets
