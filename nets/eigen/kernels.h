#pragma once
// The portable backend's kernel, declared for its table (nets/backends.cpp): every stored
// product goes to Eigen's GEMM (nets/eigen/product.cpp, compiled with the generic flags, so
// Eigen uses whatever vector unit they allow: SSE2 on baseline x86-64, NEON on ARM, AVX-512
// with -march=native). Everything else of this backend is nets' portable code.

#include "nets/backend.h"

namespace alvinn::nets::eigen {

// Columns [j_begin, j_end) of C = store(op(A)·op(B)) (nets/backend.h: Backend::product),
// summed in Eigen's order for that block's sizes; on the calling thread (Eigen's own
// threading is off).
void product(const detail::StoredProduct& p, int j_begin, int j_end);

}  // namespace alvinn::nets::eigen
