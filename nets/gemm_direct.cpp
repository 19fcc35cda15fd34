#include "nets/gemm_direct.h"

#if defined(__AVX512F__)

// GCC 12's AVX-512 shuffle intrinsics self-initialise a dummy operand (`__m512 __Y = __Y;`)
// and, once inlined here, trip -Wuninitialized (GCC bug 105593); the value is never used.
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <utility>

namespace alvinn::nets::detail {
namespace {

// Final write of one element: C = alpha·sum + beta·C (+ biases, ReLU on the last block).
inline float combine(float sum, float old, float alpha, float beta, float bias, bool relu) {
  float x = alpha * sum;
  if (beta != 0.0f) x += beta * old;
  x += bias;
  return relu ? std::max(x, 0.0f) : x;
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
    const auto mask = static_cast<__mmask16>((1u << (kc - p)) - 1u);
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

template <int... Is>
constexpr auto dot_row(std::integer_sequence<int, Is...>, auto r) {
  return std::array<DotTile, sizeof...(Is)>{&dot_tile<decltype(r)::value, Is + 1>...};
}
template <int... Rs>
constexpr auto dot_table(std::integer_sequence<int, Rs...>) {
  return std::array{
      dot_row(std::make_integer_sequence<int, kDotC>{}, std::integral_constant<int, Rs + 1>{})...};
}
constexpr auto kDotTiles = dot_table(std::make_integer_sequence<int, kDotR>{});

// One R-row × (16·V)-column tile of C = op(A)·B over all of k, vectorised along B's rows
// (masked to nr columns); op(A) is read as scalars through its two strides.
template <int R, int V>
void row_tile(int k, const float* a, std::ptrdiff_t a_row, std::ptrdiff_t a_col, const float* b,
              std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc, int nr, float alpha, float beta,
              const float* row_bias, const float* col_bias, bool relu) {
  __mmask16 mask[V];
#pragma GCC unroll 16
  for (int v = 0; v < V; ++v) {
    mask[v] = static_cast<__mmask16>((1u << std::clamp(nr - 16 * v, 0, 16)) - 1u);
  }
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

template <int... Vs>
constexpr auto row_row(std::integer_sequence<int, Vs...>, auto r) {
  return std::array<RowTile, sizeof...(Vs)>{&row_tile<decltype(r)::value, Vs + 1>...};
}
template <int... Rs>
constexpr auto row_table(std::integer_sequence<int, Rs...>) {
  return std::array{
      row_row(std::make_integer_sequence<int, kRowV>{}, std::integral_constant<int, Rs + 1>{})...};
}
constexpr auto kRowTiles = row_table(std::make_integer_sequence<int, kRowR>{});

}  // namespace

void dot_columns(int m, int j_begin, int j_end, int k, const float* a, std::ptrdiff_t lda,
                 const float* b, std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc,
                 const TileStore& store) {
  const int blocks = (k + kDotKc - 1) / kDotKc;
  const int kc_step = (k + blocks - 1) / blocks;
  for (int p0 = 0; p0 < k; p0 += kc_step) {
    const int kc = std::min(kc_step, k - p0);
    const bool first = p0 == 0;
    const bool last = p0 + kc >= k;
    const float beta = first ? store.beta : 1.0f;
    // j outer, i inner: one 4-row slice of B (kc floats each) stays in L1 while all of A's
    // rows for this k block stream from L2.
    for (int j = j_begin; j < j_end; j += kDotC) {
      const int cols = std::min(kDotC, j_end - j);
      for (int i = 0; i < m; i += kDotR) {
        const int rows = std::min(kDotR, m - i);
        kDotTiles[rows - 1][cols - 1](
            kc, a + i * lda + p0, lda, b + j * ldb + p0, ldb, c + i * ldc + j, ldc, store.alpha,
            beta, last && store.row_bias ? store.row_bias + i : nullptr,
            last && store.col_bias ? store.col_bias + j : nullptr, last && store.relu);
      }
    }
  }
}

void row_columns(int m, int j_begin, int j_end, int k, const float* a, std::ptrdiff_t a_row,
                 std::ptrdiff_t a_col, const float* b, std::ptrdiff_t ldb, float* c,
                 std::ptrdiff_t ldc, const TileStore& store) {
  const bool few_rows = m <= kFewRows;
  const int tile_rows = few_rows ? m : kRowR;
  const int tile_cols = few_rows ? 16 * kRowV : 16;
  for (int j = j_begin; j < j_end; j += tile_cols) {
    const int nr = std::min(tile_cols, j_end - j);
    const int vectors = (nr + 15) / 16;
    for (int i = 0; i < m; i += tile_rows) {
      const int rows = std::min(tile_rows, m - i);
      kRowTiles[rows - 1][vectors - 1](k, a + i * a_row, a_row, a_col, b + j, ldb, c + i * ldc + j,
                                       ldc, nr, store.alpha, store.beta,
                                       store.row_bias ? store.row_bias + i : nullptr,
                                       store.col_bias ? store.col_bias + j : nullptr, store.relu);
    }
  }
}

}  // namespace alvinn::nets::detail

#endif  // __AVX512F__

#if !defined(__AVX512F__) && defined(__AVX2__) && defined(__FMA__)

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <utility>

#include "nets/avx2_lanes.h"

namespace alvinn::nets::detail {
namespace {

// One R-row × (8·V)-column tile of C = op(A)·B over all of k (a single k block), vectorised
// along B's rows (nr columns; nothing past them is read or written), op(A) read as scalars
// through its two strides. The packed path's operations in its order: one FMA chain from
// zero per element in k order, then alpha·sum, + beta·C, + row bias, + column bias (or +0),
// ReLU: so its bits.
template <int R, int V>
void row_tile(int k, const float* a, std::ptrdiff_t a_row, std::ptrdiff_t a_col, const float* b,
              std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc, int nr, float alpha, float beta,
              const float* row_bias, const float* col_bias, bool relu) {
  int lanes[V];
#pragma GCC unroll 2
  for (int v = 0; v < V; ++v) lanes[v] = std::clamp(nr - 8 * v, 0, 8);
  __m256 acc[R][V];
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) acc[r][v] = _mm256_setzero_ps();
  }
  for (int p = 0; p < k; ++p) {
    __m256 bv[V];
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) bv[v] = load_first(b + p * ldb + 8 * v, lanes[v]);
#pragma GCC unroll 6
    for (int r = 0; r < R; ++r) {
      const __m256 av = _mm256_set1_ps(a[r * a_row + p * a_col]);
#pragma GCC unroll 2
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fmadd_ps(av, bv[v], acc[r][v]);
    }
  }
  const __m256 valpha = _mm256_set1_ps(alpha);
  const __m256 vbeta = _mm256_set1_ps(beta);
  const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 6
  for (int r = 0; r < R; ++r) {
    float* cr = c + r * ldc;
#pragma GCC unroll 2
    for (int v = 0; v < V; ++v) {
      __m256 x = _mm256_mul_ps(acc[r][v], valpha);
      if (beta != 0.0f) x = _mm256_fmadd_ps(vbeta, load_first(cr + 8 * v, lanes[v]), x);
      if (row_bias) x = _mm256_add_ps(x, _mm256_set1_ps(row_bias[r]));
      x = _mm256_add_ps(x, col_bias ? load_first(col_bias + 8 * v, lanes[v]) : zero);
      if (relu) x = _mm256_max_ps(x, zero);
      store_first(cr + 8 * v, x, lanes[v]);
    }
  }
}

using RowTile = void (*)(int, const float*, std::ptrdiff_t, std::ptrdiff_t, const float*,
                         std::ptrdiff_t, float*, std::ptrdiff_t, int, float, float, const float*,
                         const float*, bool);

// R ≤ kFewRows rows × 1–2 vectors: 12 accumulators, 2 operand vectors and a broadcast.
template <int... Rs>
constexpr auto row_table(std::integer_sequence<int, Rs...>) {
  return std::array{std::array<RowTile, 2>{&row_tile<Rs + 1, 1>, &row_tile<Rs + 1, 2>}...};
}
constexpr auto kRowTiles = row_table(std::make_integer_sequence<int, kFewRows>{});

}  // namespace

void row_columns(int m, int j_begin, int j_end, int k, const float* a, std::ptrdiff_t a_row,
                 std::ptrdiff_t a_col, const float* b, std::ptrdiff_t ldb, float* c,
                 std::ptrdiff_t ldc, const TileStore& store) {
  for (int j = j_begin; j < j_end; j += 16) {
    const int nr = std::min(16, j_end - j);
    kRowTiles[m - 1][(nr + 7) / 8 - 1](k, a, a_row, a_col, b + j, ldb, c + j, ldc, nr, store.alpha,
                                       store.beta, store.row_bias,
                                       store.col_bias ? store.col_bias + j : nullptr, store.relu);
  }
}

}  // namespace alvinn::nets::detail

#endif  // AVX2
