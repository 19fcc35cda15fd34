// The AVX2 row kernel: products C = op(A)·B with few rows (m ≤ 6: batch-1 dense layers' dX and
// dW) and one k block, read in place. It sums every element as the packed path does (one
// chain of FMAs from zero in k order, the same store), so it gives the packed path's bits
// (the backend claims stored_products_have_packed_bits).

#include <utility>

#include "nets/avx2/kernels.h"
#include "nets/avx2/simd.h"
#include "nets/backend_util.h"

namespace alvinn::nets::avx2 {
namespace {

using detail::StoredProduct;

// The row kernel takes products with at most this many rows of C and one k block of the
// packed path (k ≤ its largest block, nets/gemm.cpp).
constexpr int kFewRows = 6;
constexpr int kRowKernelMaxK = 384;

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
  for (int v = 0; v < V; ++v) lanes[v] = iclamp(nr - 8 * v, 0, 8);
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
struct RowTable {
  RowTile fn[kFewRows][2];
};

template <int... Rs>
constexpr RowTable row_table(std::integer_sequence<int, Rs...>) {
  RowTable t{};
  ((t.fn[Rs][0] = &row_tile<Rs + 1, 1>, t.fn[Rs][1] = &row_tile<Rs + 1, 2>), ...);
  return t;
}
constexpr RowTable kRowTiles = row_table(std::make_integer_sequence<int, kFewRows>{});

void row_columns(const StoredProduct& p, int j_begin, int j_end) {
  const std::ptrdiff_t a_row = p.ta ? 1 : p.lda, a_col = p.ta ? p.lda : 1;
  const detail::TileStore& store = p.whole;
  for (int j = j_begin; j < j_end; j += 16) {
    const int nr = imin(16, j_end - j);
    kRowTiles.fn[p.m - 1][(nr + 7) / 8 - 1](
        p.k, p.a, a_row, a_col, p.b + j, p.ldb, p.c + j, p.ldc, nr, store.alpha, store.beta,
        store.row_bias, store.col_bias ? store.col_bias + j : nullptr, store.relu);
  }
}

}  // namespace

bool direct_columns(const StoredProduct& p, int j_begin, int j_end) {
  // One k block (the packed path's bits), few rows: a batch-1 dense layer's dX and dW.
  if (p.tb || p.m > kFewRows || p.k > kRowKernelMaxK) return false;
  row_columns(p, j_begin, j_end);
  return true;
}

}  // namespace alvinn::nets::avx2
