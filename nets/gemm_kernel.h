#pragma once
// Internal to the GEMM core (nets/gemm.cpp): the register-blocked micro-kernel and the
// packing routines it reads from. Not for use by layers; they call nets::gemm.
//
// Packed layouts (BLIS style, row-major C):
// - A panel: kMr rows of op(A) × kc columns, stored k-major: ap[kk * kMr + r]. Rows past the
//   matrix edge are zero, so the kernel always computes a full kMr × kNr tile.
// - B panel: kc rows of op(B) × kNr columns, stored k-major: bp[kk * kNr + j], zero-padded
//   likewise.
// The kernel's k loop runs kk = 0, 1, ..., kc-1 in order, so every element of C is summed in
// one fixed order whatever the thread count (that is what makes results deterministic).

#include <cstddef>

namespace alvinn::nets::detail {

// Tile shape of the micro-kernel for the instruction set this file is compiled for.
// AVX-512: 12 × 32 (24 zmm accumulators); AVX2+FMA: 6 × 16 (12 ymm); portable: 4 × 16.
#if defined(__AVX512F__)
inline constexpr int kMr = 12;
inline constexpr int kNr = 32;
#elif defined(__AVX2__) && defined(__FMA__)
inline constexpr int kMr = 6;
inline constexpr int kNr = 16;
#else
inline constexpr int kMr = 4;
inline constexpr int kNr = 16;
#endif

// How the micro-kernel writes its tile T (= op(A)·op(B) over one k block) into C:
// C = alpha·T + beta·C, then (only if this is the last k block) + row_bias[r] + col_bias[j]
// and max(·, 0) if relu. beta == 0 never reads C. Bias pointers are already offset to the
// tile's first row / column; null means no bias.
struct TileStore {
  float alpha = 1.0f;
  float beta = 0.0f;
  const float* row_bias = nullptr;  // [rows of C] or null
  const float* col_bias = nullptr;  // [columns of C] or null
  bool relu = false;
};

// C[0:mr, 0:nr] (row stride ldc floats) ← store(Ap·Bp) over kc; 1 ≤ mr ≤ kMr, 1 ≤ nr ≤ kNr.
// ap and bp are packed panels (see top), 64-byte aligned.
void micro_kernel(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, int mr,
                  int nr, const TileStore& store);

#if defined(__AVX512F__)
// The same tile with op(A) = A read in place, row r at a + r·lda (no packed panel): for
// products that use each A panel with only one or two B panels (batch-1 convolutions),
// where packing A is a tenth of the work. Same results as micro_kernel on packed A.
// AVX-512 only; other builds always pack A.
void micro_kernel_unpacked_a(int kc, const float* a, std::ptrdiff_t lda, const float* bp, float* c,
                             std::ptrdiff_t ldc, int mr, int nr, const TileStore& store);
#endif

// Packs rows [i0, i0+mr) × columns [p0, p0+kc) of op(A) into one A panel (kMr × kc).
// trans: A is stored k × m (op(A) = Aᵀ); lda is A's row stride in floats.
void pack_a_panel(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
                  float* ap);

// Packs rows [p0, p0+kc) × columns [j0, j0+nr) of op(B) into one B panel (kc × kNr).
// trans: B is stored n × k (op(B) = Bᵀ); ldb is B's row stride in floats.
void pack_b_panel(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
                  float* bp);

}  // namespace alvinn::nets::detail
