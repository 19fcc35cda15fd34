#include "nets/gemm_kernel.h"

#include <algorithm>
#include <cstring>

#include "nets/avx2_lanes.h"

#if defined(__AVX512F__) || defined(__AVX2__)
// GCC 12's AVX-512 shuffle intrinsics self-initialise a dummy operand (`__m512 __Y = __Y;`)
// and, once inlined here, trip -Wuninitialized (GCC bug 105593); the value is never used.
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#endif

namespace alvinn::nets::detail {

#if defined(__AVX512F__)

namespace {

// Lanes j of vector v (columns 16v .. 16v+15) that lie inside the tile's nr columns.
inline __mmask16 column_mask(int nr, int v) {
  const int lanes = std::clamp(nr - 16 * v, 0, 16);
  return static_cast<__mmask16>((1u << lanes) - 1u);
}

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
  for (int r = 0; r < kMr; ++r) row[r] = kPacked ? ap + r : ap + std::min(r, mr - 1) * lda;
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

  const __mmask16 m0 = column_mask(nr, 0);
  const __mmask16 m1 = column_mask(nr, 1);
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

void micro_kernel_unpacked_a(int kc, const float* a, std::ptrdiff_t lda, const float* bp, float* c,
                             std::ptrdiff_t ldc, int mr, int nr, const TileStore& store) {
  tile<false>(kc, a, lda, bp, c, ldc, mr, nr, store);
}

#elif defined(__AVX2__) && defined(__FMA__)

namespace {

// Lane mask (all ones = store) for columns 8v .. 8v+7 inside the tile's nr columns.
inline __m256i column_mask(int nr, int v) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(nr - 8 * v), lane);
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
  const __m256i m0 = column_mask(nr, 0);
  const __m256i m1 = column_mask(nr, 1);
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

#else

// Portable kernel: plain loops over a kMr × kNr tile that the compiler may vectorise.
void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const TileStore& store) {
  float acc[kMr][kNr] = {};
  for (int kk = 0; kk < kc; ++kk) {
    for (int r = 0; r < kMr; ++r) {
      const float a = ap[r];
      for (int j = 0; j < kNr; ++j) acc[r][j] += a * bp[j];
    }
    ap += kMr;
    bp += kNr;
  }
  for (int r = 0; r < mr; ++r) {
    float* cr = c + r * ldc;
    for (int j = 0; j < nr; ++j) {
      float x = store.alpha * acc[r][j];
      if (store.beta != 0.0f) x += store.beta * cr[j];
      if (store.row_bias != nullptr) x += store.row_bias[r];
      if (store.col_bias != nullptr) x += store.col_bias[j];
      if (store.relu) x = std::max(x, 0.0f);
      cr[j] = x;
    }
  }
}

#endif

#if defined(__AVX512F__)
namespace {

// Loads a rows × cols block (rows, cols ≤ 16; the rest reads as zero) of a row-major
// matrix and transposes it: out[x] holds column x of the block, one lane per row.
inline void load_transposed_16x16(const float* src, std::ptrdiff_t ld, int rows, int cols,
                                  __m512 out[16]) {
  const auto mask = static_cast<__mmask16>((1u << cols) - 1u);
  __m512 r[16];
  for (int i = 0; i < 16; ++i) {
    r[i] = i < rows ? _mm512_maskz_loadu_ps(mask, src + i * ld) : _mm512_setzero_ps();
  }
  // Interleave 32-bit, then 64-bit elements of row pairs within each 128-bit lane ...
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  __m512 u[16];  // u[4g + x]: lane L holds column 4L + x of rows 4g .. 4g+3
  for (int g = 0; g < 4; ++g) {
    const __m512d lo0 = _mm512_castps_pd(t[4 * g]), hi0 = _mm512_castps_pd(t[4 * g + 1]);
    const __m512d lo1 = _mm512_castps_pd(t[4 * g + 2]), hi1 = _mm512_castps_pd(t[4 * g + 3]);
    u[4 * g + 0] = _mm512_castpd_ps(_mm512_unpacklo_pd(lo0, lo1));
    u[4 * g + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(lo0, lo1));
    u[4 * g + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(hi0, hi1));
    u[4 * g + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(hi0, hi1));
  }
  // ... then gather the four row groups' 128-bit lanes for each column.
  for (int x = 0; x < 4; ++x) {
    const __m512 s0 = _mm512_shuffle_f32x4(u[x], u[4 + x], _MM_SHUFFLE(2, 0, 2, 0));
    const __m512 s1 = _mm512_shuffle_f32x4(u[x], u[4 + x], _MM_SHUFFLE(3, 1, 3, 1));
    const __m512 s2 = _mm512_shuffle_f32x4(u[8 + x], u[12 + x], _MM_SHUFFLE(2, 0, 2, 0));
    const __m512 s3 = _mm512_shuffle_f32x4(u[8 + x], u[12 + x], _MM_SHUFFLE(3, 1, 3, 1));
    out[x] = _mm512_shuffle_f32x4(s0, s2, _MM_SHUFFLE(2, 0, 2, 0));
    out[8 + x] = _mm512_shuffle_f32x4(s0, s2, _MM_SHUFFLE(3, 1, 3, 1));
    out[4 + x] = _mm512_shuffle_f32x4(s1, s3, _MM_SHUFFLE(2, 0, 2, 0));
    out[12 + x] = _mm512_shuffle_f32x4(s1, s3, _MM_SHUFFLE(3, 1, 3, 1));
  }
}

}  // namespace
#endif

#if !defined(__AVX512F__) && defined(__AVX2__) && defined(__FMA__)
namespace {

static_assert(kMr == 6 && kNr == 16, "the AVX2 packers below write 6-row A and 16-column B panels");

// The first 6 lanes of v to dst[0:6] (an A panel's k step; dst[6:8] belongs to the next one).
inline void store_six(float* dst, __m256 v) {
  _mm_storeu_ps(dst, _mm256_castps256_ps128(v));
  _mm_storel_pi(reinterpret_cast<__m64*>(dst + 4), _mm256_extractf128_ps(v, 1));
}

// The AVX2 form of load_transposed_16x16: a rows × cols block (rows, cols ≤ 8; the rest
// reads as zero) of a row-major matrix, transposed: out[x] holds column x, one lane per row.
inline void load_transposed_8x8(const float* src, std::ptrdiff_t ld, int rows, int cols,
                                __m256 out[8]) {
  for (int i = 0; i < 8; ++i) {
    out[i] = i < rows ? load_first(src + i * ld, cols) : _mm256_setzero_ps();
  }
  transpose8(out);
}

}  // namespace
#endif

void pack_a_panel(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
                  float* ap) {
  if (trans) {
    // op(A) = Aᵀ: row kk of A holds column kk of op(A), so each k step is one copy.
    const float* src = a + static_cast<std::ptrdiff_t>(p0) * lda + i0;
#if defined(__AVX512F__)
    // One masked move per k step (a library memcpy + fill per 12 floats cost more than the
    // arithmetic of the small products that take this path).
    const auto rows = static_cast<__mmask16>((1u << mr) - 1u);
    const auto panel = static_cast<__mmask16>((1u << kMr) - 1u);
    for (int kk = 0; kk < kc; ++kk, src += lda, ap += kMr) {
      _mm512_mask_storeu_ps(ap, panel, _mm512_maskz_loadu_ps(rows, src));
    }
    return;
#elif defined(__AVX2__) && defined(__FMA__)
    // One masked load and a 6-float store per k step (zeros past mr), as above.
    const __m256i rows = first_lanes(mr);
    for (int kk = 0; kk < kc; ++kk, src += lda, ap += kMr) {
      store_six(ap, _mm256_maskload_ps(src, rows));
    }
    return;
#endif
    for (int kk = 0; kk < kc; ++kk, src += lda, ap += kMr) {
      if (mr == kMr) {
        std::memcpy(ap, src, sizeof(float) * kMr);
      } else {
        std::memcpy(ap, src, sizeof(float) * mr);
        std::fill(ap + mr, ap + kMr, 0.0f);
      }
    }
    return;
  }
#if defined(__AVX512F__)
  // op(A) = A: transpose 16-deep slabs in registers (rows past mr read as zero).
  const float* src = a + static_cast<std::ptrdiff_t>(i0) * lda + p0;
  const auto lanes = static_cast<__mmask16>((1u << kMr) - 1u);
  for (int kk = 0; kk < kc; kk += 16) {
    const int depth = std::min(16, kc - kk);
    __m512 col[16];
    load_transposed_16x16(src + kk, lda, mr, depth, col);
    for (int x = 0; x < depth; ++x) _mm512_mask_storeu_ps(ap + (kk + x) * kMr, lanes, col[x]);
  }
  return;
#elif defined(__AVX2__) && defined(__FMA__)
  // op(A) = A: transpose 8-deep slabs in registers (rows past mr read as zero).
  const float* src = a + static_cast<std::ptrdiff_t>(i0) * lda + p0;
  for (int kk = 0; kk < kc; kk += 8) {
    const int depth = std::min(8, kc - kk);
    __m256 col[8];
    load_transposed_8x8(src + kk, lda, mr, depth, col);
    for (int x = 0; x < depth; ++x) store_six(ap + (kk + x) * kMr, col[x]);
  }
  return;
#endif
  // op(A) = A: gather one row at a time (contiguous reads, kMr-strided writes into a
  // panel that stays in L1).
  for (int r = 0; r < mr; ++r) {
    const float* src = a + static_cast<std::ptrdiff_t>(i0 + r) * lda + p0;
    for (int kk = 0; kk < kc; ++kk) ap[kk * kMr + r] = src[kk];
  }
  for (int r = mr; r < kMr; ++r) {
    for (int kk = 0; kk < kc; ++kk) ap[kk * kMr + r] = 0.0f;
  }
}

void pack_b_panel(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
                  float* bp) {
  if (!trans) {
    const float* src = b + static_cast<std::ptrdiff_t>(p0) * ldb + j0;
#if defined(__AVX512F__)
    // Two masked moves per k step, zeros past nr (see pack_a_panel).
    const auto lo = static_cast<__mmask16>(nr >= 16 ? 0xffff : (1u << nr) - 1u);
    const auto hi = static_cast<__mmask16>(nr >= 32   ? 0xffff
                                           : nr <= 16 ? 0
                                                      : (1u << (nr - 16)) - 1u);
    for (int kk = 0; kk < kc; ++kk, src += ldb, bp += kNr) {
      _mm512_store_ps(bp, _mm512_maskz_loadu_ps(lo, src));
      _mm512_store_ps(bp + 16, nr > 16 ? _mm512_maskz_loadu_ps(hi, src + 16) : _mm512_setzero_ps());
    }
    return;
#elif defined(__AVX2__) && defined(__FMA__)
    // Two loads and two aligned stores per k step, zeros past nr (see pack_a_panel).
    const int lo = std::min(nr, 8), hi = std::max(nr - 8, 0);
    for (int kk = 0; kk < kc; ++kk, src += ldb, bp += kNr) {
      _mm256_store_ps(bp, load_first(src, lo));
      _mm256_store_ps(bp + 8, hi > 0 ? load_first(src + 8, hi) : _mm256_setzero_ps());
    }
    return;
#endif
    for (int kk = 0; kk < kc; ++kk, src += ldb, bp += kNr) {
      if (nr == kNr) {
        std::memcpy(bp, src, sizeof(float) * kNr);
      } else {
        std::memcpy(bp, src, sizeof(float) * nr);
        std::fill(bp + nr, bp + kNr, 0.0f);
      }
    }
    return;
  }
#if defined(__AVX512F__)
  // op(B) = Bᵀ: transpose 16 × 16 blocks in registers, two per 32-wide panel.
  for (int kk = 0; kk < kc; kk += 16) {
    const int depth = std::min(16, kc - kk);
    for (int h = 0; h < kNr / 16; ++h) {
      const int rows = std::clamp(nr - 16 * h, 0, 16);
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
#elif defined(__AVX2__) && defined(__FMA__)
  // op(B) = Bᵀ: transpose 8 × 8 blocks in registers, two per 16-wide panel.
  for (int kk = 0; kk < kc; kk += 8) {
    const int depth = std::min(8, kc - kk);
    for (int h = 0; h < kNr / 8; ++h) {
      const int rows = std::clamp(nr - 8 * h, 0, 8);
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
#else
  // op(B) = Bᵀ: row j of B is column j of op(B).
  for (int j = 0; j < nr; ++j) {
    const float* src = b + static_cast<std::ptrdiff_t>(j0 + j) * ldb + p0;
    for (int kk = 0; kk < kc; ++kk) bp[kk * kNr + j] = src[kk];
  }
  for (int j = nr; j < kNr; ++j) {
    for (int kk = 0; kk < kc; ++kk) bp[kk * kNr + j] = 0.0f;
  }
#endif
}

}  // namespace alvinn::nets::detail
