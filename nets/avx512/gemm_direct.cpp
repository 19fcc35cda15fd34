// The AVX-512 kernels that read thin products in place, for the shapes where packing would
// cost as much as the arithmetic:
// - dot kernel, C = A·Bᵀ with A (m×k) and B (n×k) both contiguous along k, with few rows
//   or columns of C: a dense layer's forward at batch 1, or with few outputs;
// - row kernel, C = op(A)·B with few rows (m ≤ 6, batch-1 dense layers) or few rows and
//   columns (n ≤ 16 and m < 12; with more rows the packed path's narrow tiles win),
//   vectorised along the rows of B.
// Both sum each element of C in one fixed order that depends on the shape only, never on
// which columns a thread was given (not the packed path's order).

#include <utility>

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"
#include "nets/backend_util.h"

namespace alvinn::nets::avx512 {
namespace {

using detail::StoredProduct;
using detail::TileStore;

// The row kernel takes products with at most this many rows of C (see above).
constexpr int kFewRows = 6;
// Depth of one k block of the dot kernel (C is revisited once per block with beta = 1).
constexpr int kDotKc = 1024;

// Final write of one element: C = alpha·sum + beta·C (+ biases, ReLU on the last block).
inline float combine(float sum, float old, float alpha, float beta, float bias, bool relu) {
  float x = alpha * sum;
  if (beta != 0.0f) x += beta * old;
  x += bias;
  return relu && x < 0.0f ? 0.0f : x;  // std::max(x, 0.0f): keeps −0 and NaN
}

// The horizontal sums of four vectors, in a fixed order: lane q of the result is the sum of
// the 16 lanes of v[q]. Stays in zmm registers; 13 shuffles/adds for four sums.
inline __m128 horizontal_sum4(__m512 v0, __m512 v1, __m512 v2, __m512 v3) {
  const __m512 t0 = _mm512_add_ps(_mm512_unpacklo_ps(v0, v1), _mm512_unpackhi_ps(v0, v1));
  const __m512 t1 = _mm512_add_ps(_mm512_unpacklo_ps(v2, v3), _mm512_unpackhi_ps(v2, v3));
  const __m512d d0 = _mm512_castps_pd(t0), d1 = _mm512_castps_pd(t1);
  __m512 u = _mm512_add_ps(_mm512_castpd_ps(_mm512_unpacklo_pd(d0, d1)),
                           _mm512_castpd_ps(_mm512_unpackhi_pd(d0, d1)));
  // Each 128-bit lane now holds the four partial sums of that lane: add the lanes.
  u = _mm512_add_ps(u, _mm512_shuffle_f32x4(u, u, _MM_SHUFFLE(1, 0, 3, 2)));
  u = _mm512_add_ps(u, _mm512_shuffle_f32x4(u, u, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm512_castps512_ps128(u);
}

// One R×C tile of C = A·Bᵀ over kc: R rows of A and C rows of B, both read along k 16
// floats at a time (masked tail), then one horizontal sum per element.
template <int R, int C>
void dot_tile(int kc, const float* a, std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb,
              float* c, std::ptrdiff_t ldc, float alpha, float beta, const float* row_bias,
              const float* col_bias, bool relu) {
  __m512 acc[R][C];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
    for (int q = 0; q < C; ++q) acc[r][q] = _mm512_setzero_ps();
  }
  int p = 0;
  for (; p + 16 <= kc; p += 16) {
    __m512 av[R], bv[C];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) av[r] = _mm512_loadu_ps(a + r * lda + p);
#pragma GCC unroll 16
    for (int q = 0; q < C; ++q) bv[q] = _mm512_loadu_ps(b + q * ldb + p);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
      for (int q = 0; q < C; ++q) acc[r][q] = _mm512_fmadd_ps(av[r], bv[q], acc[r][q]);
    }
  }
  if (p < kc) {
    const __mmask16 mask = lanes(kc - p);
    __m512 av[R], bv[C];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) av[r] = _mm512_maskz_loadu_ps(mask, a + r * lda + p);
#pragma GCC unroll 16
    for (int q = 0; q < C; ++q) bv[q] = _mm512_maskz_loadu_ps(mask, b + q * ldb + p);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
      for (int q = 0; q < C; ++q) acc[r][q] = _mm512_fmadd_ps(av[r], bv[q], acc[r][q]);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    alignas(16) float sums[4];
    _mm_store_ps(sums, horizontal_sum4(acc[r][0], C > 1 ? acc[r][1 % C] : zero,
                                       C > 2 ? acc[r][2 % C] : zero, C > 3 ? acc[r][3 % C] : zero));
#pragma GCC unroll 16
    for (int q = 0; q < C; ++q) {
      float& out = c[r * ldc + q];
      const float bias = (row_bias ? row_bias[r] : 0.0f) + (col_bias ? col_bias[q] : 0.0f);
      out = combine(sums[q], out, alpha, beta, bias, relu);
    }
  }
}

using DotTile = void (*)(int, const float*, std::ptrdiff_t, const float*, std::ptrdiff_t, float*,
                         std::ptrdiff_t, float, float, const float*, const float*, bool);

constexpr int kDotR = 4;  // 4×4 tile: 16 accumulators + 8 operand vectors
constexpr int kDotC = 4;

struct DotTable {
  DotTile fn[kDotR][kDotC];
};

template <int... Rs>
constexpr DotTable dot_table(std::integer_sequence<int, Rs...>) {
  DotTable t{};
  ((t.fn[Rs][0] = &dot_tile<Rs + 1, 1>, t.fn[Rs][1] = &dot_tile<Rs + 1, 2>,
    t.fn[Rs][2] = &dot_tile<Rs + 1, 3>, t.fn[Rs][3] = &dot_tile<Rs + 1, 4>),
   ...);
  return t;
}
constexpr DotTable kDotTiles = dot_table(std::make_integer_sequence<int, kDotR>{});

// One R-row × (16·V)-column tile of C = op(A)·B over all of k, vectorised along B's rows
// (masked to nr columns); op(A) is read as scalars through its two strides.
template <int R, int V>
void row_tile(int k, const float* a, std::ptrdiff_t a_row, std::ptrdiff_t a_col, const float* b,
              std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc, int nr, float alpha, float beta,
              const float* row_bias, const float* col_bias, bool relu) {
  __mmask16 mask[V];
#pragma GCC unroll 16
  for (int v = 0; v < V; ++v) mask[v] = lanes(nr - 16 * v);
  __m512 acc[R][V];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) acc[r][v] = _mm512_setzero_ps();
  }
  for (int p = 0; p < k; ++p) {
    __m512 bv[V];
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) bv[v] = _mm512_maskz_loadu_ps(mask[v], b + p * ldb + 16 * v);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const __m512 av = _mm512_set1_ps(a[r * a_row + p * a_col]);
#pragma GCC unroll 16
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
    }
  }
  const __m512 valpha = _mm512_set1_ps(alpha);
  const __m512 vbeta = _mm512_set1_ps(beta);
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    float* cr = c + r * ldc;
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) {
      __m512 x = _mm512_mul_ps(acc[r][v], valpha);
      if (beta != 0.0f) x = _mm512_fmadd_ps(vbeta, _mm512_maskz_loadu_ps(mask[v], cr + 16 * v), x);
      if (row_bias) x = _mm512_add_ps(x, _mm512_set1_ps(row_bias[r]));
      if (col_bias) x = _mm512_add_ps(x, _mm512_maskz_loadu_ps(mask[v], col_bias + 16 * v));
      if (relu) x = _mm512_max_ps(x, zero);
      _mm512_mask_storeu_ps(cr + 16 * v, mask[v], x);
    }
  }
}

using RowTile = void (*)(int, const float*, std::ptrdiff_t, std::ptrdiff_t, const float*,
                         std::ptrdiff_t, float*, std::ptrdiff_t, int, float, float, const float*,
                         const float*, bool);

// Tiles used: R ≤ 6 rows × V ≤ 4 vectors (few rows), or R ≤ 12 rows × 1 vector (few columns).
constexpr int kRowR = 12;
constexpr int kRowV = 4;

struct RowTable {
  RowTile fn[kRowR][kRowV];
};

template <int... Rs>
constexpr RowTable row_table(std::integer_sequence<int, Rs...>) {
  RowTable t{};
  ((t.fn[Rs][0] = &row_tile<Rs + 1, 1>, t.fn[Rs][1] = &row_tile<Rs + 1, 2>,
    t.fn[Rs][2] = &row_tile<Rs + 1, 3>, t.fn[Rs][3] = &row_tile<Rs + 1, 4>),
   ...);
  return t;
}
constexpr RowTable kRowTiles = row_table(std::make_integer_sequence<int, kRowR>{});

// Columns [j_begin, j_end) of C = A·Bᵀ.
void dot_columns(const StoredProduct& p, int j_begin, int j_end) {
  const TileStore& store = p.whole;
  const int blocks = (p.k + kDotKc - 1) / kDotKc;
  const int kc_step = (p.k + blocks - 1) / blocks;
  for (int p0 = 0; p0 < p.k; p0 += kc_step) {
    const int kc = imin(kc_step, p.k - p0);
    const bool first = p0 == 0;
    const bool last = p0 + kc >= p.k;
    const float beta = first ? store.beta : 1.0f;
    // j outer, i inner: one 4-row slice of B (kc floats each) stays in L1 while all of A's
    // rows for this k block stream from L2.
    for (int j = j_begin; j < j_end; j += kDotC) {
      const int cols = imin(kDotC, j_end - j);
      for (int i = 0; i < p.m; i += kDotR) {
        const int rows = imin(kDotR, p.m - i);
        kDotTiles.fn[rows - 1][cols - 1](
            kc, p.a + i * p.lda + p0, p.lda, p.b + j * p.ldb + p0, p.ldb, p.c + i * p.ldc + j,
            p.ldc, store.alpha, beta, last && store.row_bias ? store.row_bias + i : nullptr,
            last && store.col_bias ? store.col_bias + j : nullptr, last && store.relu);
      }
    }
  }
}

// Columns [j_begin, j_end) of C = op(A)·B; op(A)[i][p] is a[i·a_row + p·a_col].
void row_columns(const StoredProduct& p, int j_begin, int j_end) {
  const TileStore& store = p.whole;
  const std::ptrdiff_t a_row = p.ta ? 1 : p.lda, a_col = p.ta ? p.lda : 1;
  const bool few_rows = p.m <= kFewRows;
  const int tile_rows = few_rows ? p.m : kRowR;
  const int tile_cols = few_rows ? 16 * kRowV : 16;
  for (int j = j_begin; j < j_end; j += tile_cols) {
    const int nr = imin(tile_cols, j_end - j);
    const int vectors = (nr + 15) / 16;
    for (int i = 0; i < p.m; i += tile_rows) {
      const int rows = imin(tile_rows, p.m - i);
      kRowTiles.fn[rows - 1][vectors - 1](
          p.k, p.a + i * a_row, a_row, a_col, p.b + j, p.ldb, p.c + i * p.ldc + j, p.ldc, nr,
          store.alpha, store.beta, store.row_bias ? store.row_bias + i : nullptr,
          store.col_bias ? store.col_bias + j : nullptr, store.relu);
    }
  }
}

}  // namespace

bool direct_columns(const StoredProduct& p, int j_begin, int j_end) {
  // A·Bᵀ with few rows or columns: packing would be most of the work.
  if (!p.ta && p.tb && (p.m <= kFewRows || p.n <= 16)) {
    dot_columns(p, j_begin, j_end);
    return true;
  }
  if (!p.tb && (p.m <= kFewRows || (p.n <= 16 && p.m < 12))) {
    row_columns(p, j_begin, j_end);
    return true;
  }
  return false;
}

}  // namespace alvinn::nets::avx512
