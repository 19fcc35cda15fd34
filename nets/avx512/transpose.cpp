// nets::transpose with AVX-512 16 × 16 register transposes (nets/transpose.h).

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"

namespace alvinn::nets::avx512 {

void transpose(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
               std::ptrdiff_t ldd, const float* keep) {
  const __m512 zero = _mm512_setzero_ps();
  for (int i0 = 0; i0 < rows; i0 += 16) {
    const int ni = rows - i0 < 16 ? rows - i0 : 16;
    for (int j0 = 0; j0 < cols; j0 += 16) {
      const int nj = cols - j0 < 16 ? cols - j0 : 16;
      const __mmask16 load = lanes(nj), store = lanes(ni);
      __m512 r[16];
#pragma GCC unroll 16
      for (int i = 0; i < 16; ++i) {
        if (i < ni) {
          const std::ptrdiff_t at = (i0 + i) * lds + j0;
          r[i] = _mm512_maskz_loadu_ps(load, src + at);
          if (keep != nullptr) {
            r[i] = _mm512_maskz_mov_ps(
                _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(load, keep + at), zero, _CMP_GT_OQ), r[i]);
          }
        } else {
          r[i] = zero;
        }
      }
      transpose16(r);
#pragma GCC unroll 16
      for (int j = 0; j < 16; ++j) {
        if (j < nj) _mm512_mask_storeu_ps(dst + (j0 + j) * ldd + i0, store, r[j]);
      }
    }
  }
}

}  // namespace alvinn::nets::avx512
