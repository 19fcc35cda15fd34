#include "nets/gemm.h"

#include <Eigen/Core>

#include "common/error.h"

namespace alvinn::nets {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMajor, Eigen::Unaligned, Eigen::OuterStride<>>;
using Map = Eigen::Map<RowMajor, Eigen::Unaligned, Eigen::OuterStride<>>;

int g_threads = 1;

}  // namespace

void gemm(Trans trans_a, Trans trans_b, int m, int n, int k, float alpha, const float* a,
          int lda, const float* b, int ldb, float beta, float* c, int ldc) {
  ALVINN_CHECK(m >= 0 && n >= 0 && k >= 0);
  if (m == 0 || n == 0) return;
  Map cm(c, m, n, Eigen::OuterStride<>(ldc));
  if (k == 0) {
    if (beta == 0.0f) cm.setZero(); else cm *= beta;
    return;
  }
  const bool ta = trans_a == Trans::kYes;
  const bool tb = trans_b == Trans::kYes;
  ConstMap am(a, ta ? k : m, ta ? m : k, Eigen::OuterStride<>(lda));
  ConstMap bm(b, tb ? n : k, tb ? k : n, Eigen::OuterStride<>(ldb));
  if (beta == 0.0f) {
    cm.setZero();
  } else if (beta != 1.0f) {
    cm *= beta;
  }
  // noalias: C never aliases A or B in our layers, and it saves Eigen a temporary.
  if (!ta && !tb) cm.noalias() += alpha * am * bm;
  else if (ta && !tb) cm.noalias() += alpha * am.transpose() * bm;
  else if (!ta && tb) cm.noalias() += alpha * am * bm.transpose();
  else cm.noalias() += alpha * am.transpose() * bm.transpose();
}

void set_num_threads(int threads) {
  ALVINN_CHECK(threads >= 1);
  g_threads = threads;
  Eigen::setNbThreads(threads);
}

int num_threads() { return g_threads; }

}  // namespace alvinn::nets
