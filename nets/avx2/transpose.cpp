// nets::transpose with AVX2 8 × 8 register transposes (nets/transpose.h).

#include "nets/avx2/kernels.h"
#include "nets/avx2/simd.h"

namespace alvinn::nets::avx2 {

void transpose(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
               std::ptrdiff_t ldd, const float* keep) {
  const __m256 zero = _mm256_setzero_ps();
  for (int i0 = 0; i0 < rows; i0 += 8) {
    const int ni = rows - i0 < 8 ? rows - i0 : 8;
    for (int j0 = 0; j0 < cols; j0 += 8) {
      const int nj = cols - j0 < 8 ? cols - j0 : 8;
      __m256 r[8];
#pragma GCC unroll 8
      for (int i = 0; i < 8; ++i) {
        if (i < ni) {
          const std::ptrdiff_t at = (i0 + i) * lds + j0;
          r[i] = load_first(src + at, nj);
          if (keep != nullptr) {
            r[i] = _mm256_and_ps(r[i], _mm256_cmp_ps(load_first(keep + at, nj), zero, _CMP_GT_OQ));
          }
        } else {
          r[i] = zero;
        }
      }
      transpose8(r);
#pragma GCC unroll 8
      for (int j = 0; j < 8; ++j) {
        if (j >= nj) break;
        store_first(dst + (j0 + j) * ldd + i0, r[j], ni);
      }
    }
  }
}

}  // namespace alvinn::nets::avx2
