// The AVX2+FMA GEMM micro-kernel (6 × 16 tiles: 12 ymm accumulators) and the packers it
// reads from (layouts in nets/backend.h).

#include "nets/avx2/kernels.h"
#include "nets/avx2/simd.h"
#include "nets/backend_util.h"

namespace alvinn::nets::avx2 {
namespace {

using detail::TileStore;

static_assert(kMr == 6 && kNr == 16, "the packers below write 6-row A and 16-column B panels");

// The first 6 lanes of v to dst[0:6] (an A panel's k step; dst[6:8] belongs to the next one).
inline void store_six(float* dst, __m256 v) {
  _mm_storeu_ps(dst, _mm256_castps256_ps128(v));
  _mm_storel_pi(reinterpret_cast<__m64*>(dst + 4), _mm256_extractf128_ps(v, 1));
}

}  // namespace

void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const TileStore& store) {
  __m256 acc[kMr][2];
#pragma GCC unroll 6
  for (int r = 0; r < kMr; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_ps();

  if (nr <= 8) {
    // At most 8 columns (a dense layer with 5 outputs, the last panel of 75 or 100): the
    // right half of the panel is zeros, so skip its FMAs. Each computed lane sums the same
    // terms in the same order as below.
#pragma GCC unroll 2
    for (int kk = 0; kk < kc; ++kk) {
      const __m256 b0 = _mm256_load_ps(bp);
#pragma GCC unroll 6
      for (int r = 0; r < kMr; ++r) {
        acc[r][0] = _mm256_fmadd_ps(_mm256_broadcast_ss(ap + r), b0, acc[r][0]);
      }
      ap += kMr;
      bp += kNr;
    }
  } else {
#pragma GCC unroll 2
    for (int kk = 0; kk < kc; ++kk) {
      const __m256 b0 = _mm256_load_ps(bp);
      const __m256 b1 = _mm256_load_ps(bp + 8);
#pragma GCC unroll 6
      for (int r = 0; r < kMr; ++r) {
        const __m256 a = _mm256_broadcast_ss(ap + r);
        acc[r][0] = _mm256_fmadd_ps(a, b0, acc[r][0]);
        acc[r][1] = _mm256_fmadd_ps(a, b1, acc[r][1]);
      }
      ap += kMr;
      bp += kNr;
    }
  }

  // Whole vectors move with plain loads and stores: AMD's masked stores (vmaskmovps) cost
  // about ten times a plain one, and were most of the time of products with a small k.
  const __m256i m0 = first_lanes(nr);
  const __m256i m1 = first_lanes(nr - 8);
  const bool whole0 = nr >= 8, whole1 = nr >= 16, has1 = nr > 8;
  const auto load0 = [&](const float* p) {
    return whole0 ? _mm256_loadu_ps(p) : _mm256_maskload_ps(p, m0);
  };
  const auto load1 = [&](const float* p) {
    return whole1 ? _mm256_loadu_ps(p) : has1 ? _mm256_maskload_ps(p, m1) : _mm256_setzero_ps();
  };
  const __m256 alpha = _mm256_set1_ps(store.alpha);
  const __m256 beta = _mm256_set1_ps(store.beta);
  const __m256 zero = _mm256_setzero_ps();
  __m256 cb0 = zero, cb1 = zero;
  if (store.col_bias != nullptr) {
    cb0 = load0(store.col_bias);
    cb1 = load1(store.col_bias + 8);
  }
#pragma GCC unroll 6
  for (int r = 0; r < kMr; ++r) {
    if (r >= mr) break;
    float* cr = c + r * ldc;
    __m256 x0 = _mm256_mul_ps(acc[r][0], alpha);
    __m256 x1 = _mm256_mul_ps(acc[r][1], alpha);
    if (store.beta != 0.0f) {
      x0 = _mm256_fmadd_ps(beta, load0(cr), x0);
      x1 = _mm256_fmadd_ps(beta, load1(cr + 8), x1);
    }
    if (store.row_bias != nullptr) {
      const __m256 rb = _mm256_set1_ps(store.row_bias[r]);
      x0 = _mm256_add_ps(x0, rb);
      x1 = _mm256_add_ps(x1, rb);
    }
    x0 = _mm256_add_ps(x0, cb0);
    x1 = _mm256_add_ps(x1, cb1);
    if (store.relu) {
      x0 = _mm256_max_ps(x0, zero);
      x1 = _mm256_max_ps(x1, zero);
    }
    if (whole0) {
      _mm256_storeu_ps(cr, x0);
    } else {
      store_first(cr, x0, nr);
    }
    if (whole1) {
      _mm256_storeu_ps(cr + 8, x1);
    } else if (has1) {
      store_first(cr + 8, x1, nr - 8);
    }
  }
}

void pack_a(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
            float* ap) {
  if (trans) {
    // op(A) = Aᵀ: row kk of A holds column kk of op(A): one masked load and a 6-float store
    // per k step (zeros past mr).
    const float* src = a + static_cast<std::ptrdiff_t>(p0) * lda + i0;
    const __m256i rows = first_lanes(mr);
    for (int kk = 0; kk < kc; ++kk, src += lda, ap += kMr) {
      store_six(ap, _mm256_maskload_ps(src, rows));
    }
    return;
  }
  // op(A) = A: transpose 8-deep slabs in registers (rows past mr read as zero).
  const float* src = a + static_cast<std::ptrdiff_t>(i0) * lda + p0;
  for (int kk = 0; kk < kc; kk += 8) {
    const int depth = imin(8, kc - kk);
    __m256 col[8];
    load_transposed_8x8(src + kk, lda, mr, depth, col);
    for (int x = 0; x < depth; ++x) store_six(ap + (kk + x) * kMr, col[x]);
  }
}

void pack_b(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
            float* bp) {
  if (!trans) {
    // Two loads and two aligned stores per k step, zeros past nr.
    const float* src = b + static_cast<std::ptrdiff_t>(p0) * ldb + j0;
    const int lo = imin(nr, 8), hi = imax(nr - 8, 0);
    for (int kk = 0; kk < kc; ++kk, src += ldb, bp += kNr) {
      _mm256_store_ps(bp, load_first(src, lo));
      _mm256_store_ps(bp + 8, hi > 0 ? load_first(src + 8, hi) : _mm256_setzero_ps());
    }
    return;
  }
  // op(B) = Bᵀ: transpose 8 × 8 blocks in registers, two per 16-wide panel.
  for (int kk = 0; kk < kc; kk += 8) {
    const int depth = imin(8, kc - kk);
    for (int h = 0; h < kNr / 8; ++h) {
      const int rows = iclamp(nr - 8 * h, 0, 8);
      if (rows == 0) {
        for (int x = 0; x < depth; ++x) {
          _mm256_store_ps(bp + (kk + x) * kNr + 8 * h, _mm256_setzero_ps());
        }
        continue;
      }
      __m256 col[8];
      load_transposed_8x8(b + static_cast<std::ptrdiff_t>(j0 + 8 * h) * ldb + p0 + kk, ldb, rows,
                          depth, col);
      for (int x = 0; x < depth; ++x) _mm256_store_ps(bp + (kk + x) * kNr + 8 * h, col[x]);
    }
  }
}

}  // namespace alvinn::nets::avx2
