#include "nets/transpose.h"

#include "nets/avx2_lanes.h"

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

namespace alvinn::nets {
namespace {

#if defined(__AVX512F__)

inline __mmask16 lanes(int count) {
  return count >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << count) - 1u);
}

// r[i] (row i, 16 lanes) becomes column i: afterwards r[j] holds the old lane j of every row.
// Four rounds: interleave pairs of rows, then pairs of pairs (64-bit), then 128-bit lanes
// twice.
inline void transpose16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    r[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44);
    r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xee);
    r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xee);
  }
  for (int h = 0; h < 16; h += 8) {
    for (int i = 0; i < 4; ++i) {
      t[h + i] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0x88);
      t[h + i + 4] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0xdd);
    }
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xdd);
  }
}

#elif defined(__AVX2__) && defined(__FMA__)

using detail::load_first;
using detail::store_first;
using detail::transpose8;

#endif

}  // namespace

void transpose(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
               std::ptrdiff_t ldd, const float* keep) {
#if defined(__AVX512F__)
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
#elif defined(__AVX2__) && defined(__FMA__)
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
        float* d = dst + (j0 + j) * ldd + i0;
        store_first(d, r[j], ni);
      }
    }
  }
#else
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const float v = src[i * lds + j];
      dst[j * ldd + i] = keep == nullptr || keep[i * lds + j] > 0.0f ? v : 0.0f;
    }
  }
#endif
}

}  // namespace alvinn::nets
