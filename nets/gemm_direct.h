#pragma once
// Internal to the GEMM core (nets/gemm.cpp): kernels that read A and B in place, with no
// packing, for the shapes where packing would cost as much as the arithmetic:
// - dot kernel, C = A·Bᵀ with A (m×k) and B (n×k) both contiguous along k, with few rows
//   or columns of C: a dense layer's forward at batch 1, or with few outputs;
// - row kernel, C = op(A)·B with few rows (m ≤ 6, batch-1 dense layers) or few rows and
//   columns (n ≤ 16 and m < 12; with more rows the packed path's narrow tiles win),
//   vectorised along the rows of B.
// Both sum each element of C in one fixed order that depends on the shape only, never on
// which columns a thread was given. AVX-512 builds have both; AVX2 builds the row kernel
// for few rows and one k block only (see kHaveRowKernelOnly).

#include <cstddef>

#include "nets/gemm_kernel.h"

namespace alvinn::nets::detail {

// True when this build has the direct kernels (AVX-512 only; otherwise everything goes
// through the packed path, which handles every shape).
#if defined(__AVX512F__)
inline constexpr bool kHaveDirectKernels = true;
#else
inline constexpr bool kHaveDirectKernels = false;
#endif

// AVX2 + FMA builds without AVX-512 have the row kernel alone, for products with few rows
// and one k block (k ≤ kRowKernelMaxK): then it sums every element as the packed path does
// (one chain of FMAs from zero in k order, the same store), so it gives the packed path's
// bits.
#if !defined(__AVX512F__) && defined(__AVX2__) && defined(__FMA__)
inline constexpr bool kHaveRowKernelOnly = true;
#else
inline constexpr bool kHaveRowKernelOnly = false;
#endif
inline constexpr int kRowKernelMaxK = 384;

// The row kernel is used for products with at most this many rows of C (see above).
inline constexpr int kFewRows = 6;

// Depth of one k block of the dot kernel (C is revisited once per block with beta = 1).
inline constexpr int kDotKc = 1024;

// C[m × (j_end-j_begin)] columns [j_begin, j_end) ← store(A·Bᵀ); A is m×k (row stride
// lda), B is n×k (row stride ldb). `store` applies beta on the first k block and the
// epilogue on the last (its bias pointers are for the whole C, not offset).
void dot_columns(int m, int j_begin, int j_end, int k, const float* a, std::ptrdiff_t lda,
                 const float* b, std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc,
                 const TileStore& store);

// Same contract for C = op(A)·B with B k×n (row stride ldb) not transposed; op(A)[i][p] is
// a[i·a_row + p·a_col] (A: a_row = lda, a_col = 1; Aᵀ: a_row = 1, a_col = lda). On AVX2
// builds (kHaveRowKernelOnly): m ≤ kFewRows and k ≤ kRowKernelMaxK only.
void row_columns(int m, int j_begin, int j_end, int k, const float* a, std::ptrdiff_t a_row,
                 std::ptrdiff_t a_col, const float* b, std::ptrdiff_t ldb, float* c,
                 std::ptrdiff_t ldc, const TileStore& store);

}  // namespace alvinn::nets::detail
