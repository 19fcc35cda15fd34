#pragma once
// The GEMM at the heart of alvinn's networks. Each layer's product is one call of this per
// batch (never a loop over samples), except the convolutions that the direct kernels of
// nets/conv_direct.h take, which sum exactly as this GEMM does. Matrices are row-major
// float32 with explicit leading dimensions (the number of floats between the starts of two
// rows).
//
// Implementation (nets/gemm.cpp, the driver, and the kernels of the backend the Compute names,
// nets/backend.h): on AVX-512 and AVX2 a packed, cache-blocked GEMM with a register-blocked
// micro-kernel (12×32 and 6×16 tiles) and in-place kernels for thin shapes; on the portable
// backend Eigen's GEMM. Work is split over column blocks of C on the Compute's pool. Each
// element of C is computed by one thread in an order fixed by the shape, so results are
// bit-for-bit identical for any thread count (for one backend on one CPU). After the first
// call of a given size a call allocates nothing (packing buffers are thread-local and only
// grow).

#include "nets/compute.h"

namespace alvinn::nets {

enum class Trans { kNo, kYes };

// C[m×n] = alpha · op(A)[m×k] · op(B)[k×n] + beta · C, all row-major.
// op(A) is A (stored m×k, lda ≥ k) or Aᵀ (stored k×m, lda ≥ m); likewise op(B).
// beta == 0 overwrites C without reading it (C may hold NaN). Allocates nothing on the
// caller's side; runs on cx's backend and threads. C must not alias A or B.
void gemm(const Compute& cx, Trans trans_a, Trans trans_b, int m, int n, int k, float alpha,
          const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc);

// Activation applied by the fused epilogue below.
enum class Activation { kNone, kRelu };

// Work fused into the GEMM's final write of C, so a layer needs no extra pass over its
// output. Pointers are borrowed for the call only; null means "none".
struct Epilogue {
  // [m] floats: row_bias[i] is added to every element of row i. A convolution whose output
  // is C[out_channels × (batch·pixels)] = W · cols passes its bias here.
  const float* row_bias = nullptr;
  // [n] floats: col_bias[j] is added to every element of column j. A dense layer computing
  // Y[batch × out] = X · Wᵀ passes its bias here.
  const float* col_bias = nullptr;
  // Applied last, after bias: kRelu gives max(x, 0).
  Activation activation = Activation::kNone;
  // Called with [row_begin, row_end) when those rows of C are final, so a consumer can read
  // them while they are still in cache (conv backward: col2im of each finished block of
  // pixels). Calls come on the calling thread, in increasing row order, and cover [0, m)
  // exactly once; on the packed path with one column block and one k block (n ≤ 4096 and
  // k ≤ 384 on AVX-512) on one thread, once per row block, otherwise once at the end (always
  // at the end on the Eigen backend).
  // The callback must not call gemm itself: the caller's packing buffers are in use.
  void (*rows_done)(void* ctx, int row_begin, int row_end) = nullptr;
  void* rows_done_ctx = nullptr;
};

// C = act(alpha · op(A)·op(B) + beta · C + row_bias[i] + col_bias[j]): the same GEMM as
// above with the epilogue fused into its last write of C (no second pass over C, one
// rounding of the product as in gemm, then the bias add). With a default Epilogue it
// gives bit-for-bit the same C as gemm.
void gemm(const Compute& cx, Trans trans_a, Trans trans_b, int m, int n, int k, float alpha,
          const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc,
          const Epilogue& epilogue);

// A B operand that is never stored as a matrix: the GEMM asks for it one packed panel at a
// time (an "implicit GEMM", e.g. im2col columns gathered straight from the image).
// pack(ctx, p0, kc, j0, nr, width, bp) writes rows [p0, p0+kc) × columns [j0, j0+nr) of
// op(B) into bp as kc rows of `width` floats each (bp[kk·width + j]), zeros for j ≥ nr; bp
// is 64-byte aligned; width is gemm_panel_width of the Compute the GEMM runs on. Called from
// several GEMM threads at once (for different panels).
struct PanelSource {
  void (*pack)(const void* ctx, int p0, int kc, int j0, int nr, int width, float* bp) = nullptr;
  const void* ctx = nullptr;  // borrowed for the call
};

// Columns per packed B panel of cx's backend (32 on AVX-512, 16 on AVX2 and Eigen).
int gemm_panel_width(const Compute& cx);

// Depth of the k blocks the packed path splits a product of depth k into. Each element of
// C is the first block's sum, then C = block sum + C for each further block, then the
// epilogue: kernels outside the GEMM that must give its results bit for bit
// (nets/conv_direct.h) sum in the same blocks.
int gemm_k_block(int k);

// C[m×n] = act(alpha · op(A)·B + beta · C + biases) with B given by `b` (k×n, packed on the
// fly), always on the packed path (on the Eigen backend: gathered into a matrix for Eigen's
// product); results are deterministic for any thread count and, on the x86 backends,
// bit-for-bit those of gemm() on the packed path with B materialised. Same rules as gemm.
// Tiny products always run on the calling thread (splitting them costs more than it saves).
void gemm(const Compute& cx, Trans trans_a, int m, int n, int k, float alpha, const float* a,
          int lda, const PanelSource& b, float beta, float* c, int ldc, const Epilogue& epilogue);

}  // namespace alvinn::nets
