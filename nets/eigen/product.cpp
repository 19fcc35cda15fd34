// Eigen's GEMM as the portable backend's multiply: Eigen::Map views of the row-major operands
// and noalias() products, so no temporary is made, then the rest of the store (biases, ReLU)
// in one pass over the block.

// Eigen never starts threads of its own: the GEMM driver splits work (nets/gemm.cpp), in
// blocks fixed by the shape, so results do not depend on the thread count.
#define EIGEN_DONT_PARALLELIZE
// Eigen's GEMM puts its packing buffers on the stack up to this size and on the heap past
// it; the products of a training step need up to ~2 MB, and forward/backward must not
// allocate (nets/layer.h).
#define EIGEN_STACK_ALLOCATION_LIMIT (4 * 1024 * 1024)

#include <Eigen/Core>

#include "nets/eigen/kernels.h"

namespace alvinn::nets::eigen {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstView = Eigen::Map<const RowMajor, Eigen::Unaligned, Eigen::OuterStride<>>;
using View = Eigen::Map<RowMajor, Eigen::Unaligned, Eigen::OuterStride<>>;

// C = alpha·A·B + beta·C (beta == 0: C is not read). alpha = 1, what every layer passes, is
// kept out of the expression: Eigen evaluates a scaled operand of a matrix-vector product
// (batch 1) into a heap temporary.
template <class A, class B>
void multiply(const A& a, const B& b, float alpha, float beta, View& c) {
  if (beta == 0.0f) {
    if (alpha == 1.0f) {
      c.noalias() = a * b;
    } else {
      c.noalias() = (alpha * a) * b;
    }
    return;
  }
  if (beta != 1.0f) c *= beta;
  if (alpha == 1.0f) {
    c.noalias() += a * b;
  } else {
    c.noalias() += (alpha * a) * b;
  }
}

}  // namespace

void product(const detail::StoredProduct& p, int j_begin, int j_end) {
  const int w = j_end - j_begin;
  View c(p.c + j_begin, p.m, w, Eigen::OuterStride<>(p.ldc));
  const ConstView a(p.a, p.ta ? p.k : p.m, p.ta ? p.m : p.k, Eigen::OuterStride<>(p.lda));
  const ConstView b = p.tb ? ConstView(p.b + j_begin * p.ldb, w, p.k, Eigen::OuterStride<>(p.ldb))
                           : ConstView(p.b + j_begin, p.k, w, Eigen::OuterStride<>(p.ldb));
  const detail::TileStore& s = p.whole;
  if (!p.ta && !p.tb) multiply(a, b, s.alpha, s.beta, c);
  if (p.ta && !p.tb) multiply(a.transpose(), b, s.alpha, s.beta, c);
  if (!p.ta && p.tb) multiply(a, b.transpose(), s.alpha, s.beta, c);
  if (p.ta && p.tb) multiply(a.transpose(), b.transpose(), s.alpha, s.beta, c);
  if (s.row_bias != nullptr) c.colwise() += Eigen::Map<const Eigen::VectorXf>(s.row_bias, p.m);
  if (s.col_bias != nullptr) {
    c.rowwise() += Eigen::Map<const Eigen::RowVectorXf>(s.col_bias + j_begin, w);
  }
  // max(x, 0) as std::max(x, 0.0f) has it (−0 and NaN stay), like the other backends.
  if (s.relu) c = c.unaryExpr([](float x) { return x < 0.0f ? 0.0f : x; });
}

}  // namespace alvinn::nets::eigen
