#pragma once
// The GEMM at the heart of alvinn's networks. Every layer's forward and backward is one
// call of this per batch (never a loop over samples). Matrices are row-major float32 with
// explicit leading dimensions (the number of floats between the starts of two rows).

namespace alvinn::nets {

enum class Trans { kNo, kYes };

// C[m×n] = alpha · op(A)[m×k] · op(B)[k×n] + beta · C, all row-major.
// op(A) is A (stored m×k, lda ≥ k) or Aᵀ (stored k×m, lda ≥ m); likewise op(B).
// beta == 0 overwrites C without reading it (C may hold NaN). Allocates nothing on the
// caller's side; runs on the threads set by set_num_threads.
void gemm(Trans trans_a, Trans trans_b, int m, int n, int k, float alpha, const float* a,
          int lda, const float* b, int ldb, float beta, float* c, int ldc);

// Number of threads the GEMM core may use (≥ 1). With 1 thread every result is
// bit-for-bit deterministic. Applies process-wide.
void set_num_threads(int threads);
int num_threads();

}  // namespace alvinn::nets
