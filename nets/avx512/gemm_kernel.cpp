// The AVX-512 GEMM micro-kernel (12 × 32 tiles: 24 zmm accumulators) and the packers it
// reads from (layouts in nets/backend.h).

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"
#include "nets/backend_util.h"

namespace alvinn::nets::avx512 {
namespace {

using detail::TileStore;

// The tile body. kPacked: A is a packed panel (element (r, kk) at ap[kk·kMr + r]);
// otherwise A is read in place, row r at ap + r·lda (rows past mr read row mr − 1, whose
// results are never stored).
template <bool kPacked>
void tile(int kc, const float* ap, std::ptrdiff_t lda, const float* bp, float* c,
          std::ptrdiff_t ldc, int mr, int nr, const TileStore& store) {
  __m512 acc[kMr][2];
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  const float* row[kMr];
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) row[r] = kPacked ? ap + r : ap + imin(r, mr - 1) * lda;
  constexpr int kStep = kPacked ? kMr : 1;

  if (nr <= 16) {
    // A tile of at most 16 columns (a batch-1 convolution of 9 pixels, the last panel of
    // 75 taps): the right half of the panel is zeros, so skip its FMAs. Each computed lane
    // sums the same terms in the same order as below.
#pragma GCC unroll 2
    for (int kk = 0; kk < kc; ++kk) {
      const __m512 b0 = _mm512_load_ps(bp);
#pragma GCC unroll 12
      for (int r = 0; r < kMr; ++r) {
        acc[r][0] = _mm512_fmadd_ps(_mm512_set1_ps(row[r][kk * kStep]), b0, acc[r][0]);
      }
      bp += kNr;
    }
  } else {
    // 24 FMAs per k step against 2 vector loads and 12 broadcasts: FMA-bound on AVX-512.
#pragma GCC unroll 2
    for (int kk = 0; kk < kc; ++kk) {
      const __m512 b0 = _mm512_load_ps(bp);
      const __m512 b1 = _mm512_load_ps(bp + 16);
#pragma GCC unroll 12
      for (int r = 0; r < kMr; ++r) {
        const __m512 a = _mm512_set1_ps(row[r][kk * kStep]);
        acc[r][0] = _mm512_fmadd_ps(a, b0, acc[r][0]);
        acc[r][1] = _mm512_fmadd_ps(a, b1, acc[r][1]);
      }
      bp += kNr;
    }
  }

  const __mmask16 m0 = lanes(nr);
  const __mmask16 m1 = lanes(nr - 16);
  const __m512 alpha = _mm512_set1_ps(store.alpha);
  const __m512 beta = _mm512_set1_ps(store.beta);
  const __m512 zero = _mm512_setzero_ps();
  __m512 cb0 = zero, cb1 = zero;
  if (store.col_bias != nullptr) {
    cb0 = _mm512_maskz_loadu_ps(m0, store.col_bias);
    cb1 = _mm512_maskz_loadu_ps(m1, store.col_bias + 16);
  }
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) {
    if (r >= mr) break;
    float* cr = c + r * ldc;
    __m512 x0 = _mm512_mul_ps(acc[r][0], alpha);
    __m512 x1 = _mm512_mul_ps(acc[r][1], alpha);
    if (store.beta != 0.0f) {
      x0 = _mm512_fmadd_ps(beta, _mm512_maskz_loadu_ps(m0, cr), x0);
      x1 = _mm512_fmadd_ps(beta, _mm512_maskz_loadu_ps(m1, cr + 16), x1);
    }
    if (store.row_bias != nullptr) {
      const __m512 rb = _mm512_set1_ps(store.row_bias[r]);
      x0 = _mm512_add_ps(x0, rb);
      x1 = _mm512_add_ps(x1, rb);
    }
    x0 = _mm512_add_ps(x0, cb0);
    x1 = _mm512_add_ps(x1, cb1);
    if (store.relu) {
      x0 = _mm512_max_ps(x0, zero);
      x1 = _mm512_max_ps(x1, zero);
    }
    _mm512_mask_storeu_ps(cr, m0, x0);
    _mm512_mask_storeu_ps(cr + 16, m1, x1);
  }
}

}  // namespace

void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const TileStore& store) {
  tile<true>(kc, ap, 0, bp, c, ldc, mr, nr, store);
}

void micro_kernel_in_place_a(int kc, const float* a, std::ptrdiff_t lda, const float* bp, float* c,
                             std::ptrdiff_t ldc, int mr, int nr, const TileStore& store) {
  tile<false>(kc, a, lda, bp, c, ldc, mr, nr, store);
}

void pack_a(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
            float* ap) {
  if (trans) {
    // op(A) = Aᵀ: row kk of A holds column kk of op(A), so each k step is one masked move
    // (a library memcpy + fill per 12 floats cost more than the arithmetic of the small
    // products that take this path).
    const float* src = a + static_cast<std::ptrdiff_t>(p0) * lda + i0;
    const __mmask16 rows = lanes(mr);
    const __mmask16 panel = lanes(kMr);
    for (int kk = 0; kk < kc; ++kk, src += lda, ap += kMr) {
      _mm512_mask_storeu_ps(ap, panel, _mm512_maskz_loadu_ps(rows, src));
    }
    return;
  }
  // op(A) = A: transpose 16-deep slabs in registers (rows past mr read as zero).
  const float* src = a + static_cast<std::ptrdiff_t>(i0) * lda + p0;
  const __mmask16 panel = lanes(kMr);
  for (int kk = 0; kk < kc; kk += 16) {
    const int depth = imin(16, kc - kk);
    __m512 col[16];
    load_transposed_16x16(src + kk, lda, mr, depth, col);
    for (int x = 0; x < depth; ++x) _mm512_mask_storeu_ps(ap + (kk + x) * kMr, panel, col[x]);
  }
}

void pack_b(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
            float* bp) {
  if (!trans) {
    // Two masked moves per k step, zeros past nr (see pack_a).
    const float* src = b + static_cast<std::ptrdiff_t>(p0) * ldb + j0;
    const __mmask16 lo = lanes(nr);
    const __mmask16 hi = lanes(nr - 16);
    for (int kk = 0; kk < kc; ++kk, src += ldb, bp += kNr) {
      _mm512_store_ps(bp, _mm512_maskz_loadu_ps(lo, src));
      _mm512_store_ps(bp + 16, nr > 16 ? _mm512_maskz_loadu_ps(hi, src + 16) : _mm512_setzero_ps());
    }
    return;
  }
  // op(B) = Bᵀ: transpose 16 × 16 blocks in registers, two per 32-wide panel.
  for (int kk = 0; kk < kc; kk += 16) {
    const int depth = imin(16, kc - kk);
    for (int h = 0; h < kNr / 16; ++h) {
      const int rows = iclamp(nr - 16 * h, 0, 16);
      if (rows == 0) {
        for (int x = 0; x < depth; ++x) {
          _mm512_store_ps(bp + (kk + x) * kNr + 16 * h, _mm512_setzero_ps());
        }
        continue;
      }
      __m512 col[16];
      load_transposed_16x16(b + static_cast<std::ptrdiff_t>(j0 + 16 * h) * ldb + p0 + kk, ldb, rows,
                            depth, col);
      for (int x = 0; x < depth; ++x) _mm512_store_ps(bp + (kk + x) * kNr + 16 * h, col[x]);
    }
  }
}

}  // namespace alvinn::nets::avx512
