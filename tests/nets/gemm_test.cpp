#include "nets/gemm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "nets/backend.h"
#include "nets/thread_pool.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

using testing::isa_param_name;
using testing::isa_threads_param_name;
using testing::test_isas;

constexpr double kRelTol = testing::kProductRelTol;
constexpr float kGuard = 12345.0f;  // written around C to catch out-of-bounds stores

struct Case {
  Trans ta = Trans::kNo;
  Trans tb = Trans::kNo;
  int m = 1;
  int n = 1;
  int k = 1;
  int pad = 0;  // extra floats per row in A, B and C (leading dimension > width)
  float alpha = 1.0f;
  float beta = 0.0f;
};

std::vector<float> random_vector(std::size_t size, std::mt19937& rng) {
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> v(size);
  for (auto& x : v) x = dist(rng);
  return v;
}

// Operands and a naive double-precision reference for one case.
struct Operands {
  int lda, ldb, ldc;
  std::vector<float> a, b, c0;
  std::vector<double> expect, scale;  // reference C and Σ|terms| per element

  Operands(const Case& t, std::mt19937& rng) {
    const bool ta = t.ta == Trans::kYes;
    const bool tb = t.tb == Trans::kYes;
    lda = (ta ? t.m : t.k) + t.pad;
    ldb = (tb ? t.k : t.n) + t.pad;
    ldc = t.n + t.pad;
    a = random_vector(static_cast<std::size_t>(ta ? t.k : t.m) * lda + 1, rng);
    b = random_vector(static_cast<std::size_t>(tb ? t.n : t.k) * ldb + 1, rng);
    c0 = random_vector(static_cast<std::size_t>(t.m) * ldc, rng);
    for (int i = 0; i < t.m; ++i) {
      for (int j = t.n; j < ldc; ++j) c0[i * ldc + j] = kGuard;
    }
    expect.assign(static_cast<std::size_t>(t.m) * t.n, 0.0);
    scale.assign(expect.size(), 0.0);
    for (int i = 0; i < t.m; ++i) {
      for (int j = 0; j < t.n; ++j) {
        double sum = 0.0, abs_sum = 0.0;
        for (int p = 0; p < t.k; ++p) {
          const double x = ta ? a[p * lda + i] : a[i * lda + p];
          const double y = tb ? b[j * ldb + p] : b[p * ldb + j];
          sum += x * y;
          abs_sum += std::abs(x * y);
        }
        double e = t.alpha * sum;
        if (t.beta != 0.0f) e += double{t.beta} * c0[i * ldc + j];
        expect[i * t.n + j] = e;
        scale[i * t.n + j] = std::abs(t.alpha) * abs_sum + std::abs(t.beta) + 1e-30;
      }
    }
  }
};

std::vector<float> run(const Compute& cx, const Case& t, const Operands& o,
                       const Epilogue* ep = nullptr) {
  std::vector<float> c = o.c0;
  if (t.beta == 0.0f) {
    // beta == 0 must not read C: poison it.
    for (int i = 0; i < t.m; ++i) {
      for (int j = 0; j < t.n; ++j) c[i * o.ldc + j] = std::numeric_limits<float>::quiet_NaN();
    }
  }
  if (ep != nullptr) {
    gemm(cx, t.ta, t.tb, t.m, t.n, t.k, t.alpha, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta,
         c.data(), o.ldc, *ep);
  } else {
    gemm(cx, t.ta, t.tb, t.m, t.n, t.k, t.alpha, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta,
         c.data(), o.ldc);
  }
  return c;
}

void expect_matches(const Case& t, const Operands& o, const std::vector<float>& c) {
  int bad = 0;
  for (int i = 0; i < t.m && bad < 5; ++i) {
    for (int j = 0; j < o.ldc && bad < 5; ++j) {
      const float got = c[i * o.ldc + j];
      if (j >= t.n) {
        if (got != kGuard) ++bad;
        EXPECT_EQ(got, kGuard) << "store outside C at " << i << "," << j;
        continue;
      }
      const double want = o.expect[i * t.n + j];
      const double tol = kRelTol * o.scale[i * t.n + j];
      if (!(std::abs(got - want) <= tol)) ++bad;
      EXPECT_NEAR(got, want, tol) << "C(" << i << "," << j << ") m=" << t.m << " n=" << t.n
                                  << " k=" << t.k << " ta=" << (t.ta == Trans::kYes)
                                  << " tb=" << (t.tb == Trans::kYes) << " pad=" << t.pad
                                  << " alpha=" << t.alpha << " beta=" << t.beta;
    }
  }
}

// Every case runs on each backend this CPU has, on one and on two threads.
class GemmThreads : public ::testing::TestWithParam<std::tuple<Isa, int>> {
 protected:
  GemmThreads()
      : pool_(std::make_unique<ThreadPool>(std::get<1>(GetParam()))),
        cx_(std::get<0>(GetParam()), pool_.get()) {}
  void check(const Case& t, std::mt19937& rng) const {
    const Operands o(t, rng);
    expect_matches(t, o, run(cx_, t, o));
  }
  std::unique_ptr<ThreadPool> pool_;
  Compute cx_;
};

TEST_P(GemmThreads, OddShapesAllTransposesMatchNaive) {
  std::mt19937 rng(1);
  const int sizes[] = {1, 3, 7, 17, 33, 65, 129};
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      for (int m : sizes) {
        for (int n : sizes) {
          for (int k : sizes) {
            if (static_cast<long>(m) * n * k > 300000) continue;
            check({ta, tb, m, n, k}, rng);
          }
        }
      }
    }
  }
}

TEST_P(GemmThreads, LayerShapesWithSeveralBlocksMatchNaive) {
  std::mt19937 rng(2);
  // Conv forward (M = out channels, K = C·kh·kw, N = pixels·batch), the two backward
  // products, a dense layer, and shapes that cross the k, m and n block sizes.
  const Case cases[] = {
      {Trans::kNo, Trans::kNo, 24, 182 * 4, 75},   {Trans::kNo, Trans::kNo, 36, 25 * 16, 600},
      {Trans::kNo, Trans::kYes, 36, 600, 25 * 16}, {Trans::kYes, Trans::kNo, 600, 400, 36},
      {Trans::kNo, Trans::kYes, 64, 100, 432},     {Trans::kNo, Trans::kNo, 5, 4200, 9},
      {Trans::kYes, Trans::kYes, 150, 70, 1000},   {Trans::kNo, Trans::kNo, 1, 100, 432},
      {Trans::kNo, Trans::kYes, 1, 30, 100},       {Trans::kNo, Trans::kNo, 300, 1, 777},
  };
  for (const Case& t : cases) check(t, rng);
}

TEST_P(GemmThreads, LeadingDimensionsWiderThanRowsAreRespected) {
  std::mt19937 rng(3);
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      check({ta, tb, 13, 37, 19, 5}, rng);
      check({ta, tb, 40, 70, 400, 3}, rng);
    }
  }
}

TEST_P(GemmThreads, AlphaAndBetaScaleAsSpecified) {
  std::mt19937 rng(4);
  for (float alpha : {1.0f, -0.5f, 0.0f}) {
    for (float beta : {0.0f, 1.0f, 0.75f}) {
      for (Trans ta : {Trans::kNo, Trans::kYes}) {
        check({ta, Trans::kNo, 29, 45, 400, 2, alpha, beta}, rng);
        check({ta, Trans::kYes, 7, 3, 1, 1, alpha, beta}, rng);
      }
    }
  }
}

TEST_P(GemmThreads, ZeroDepthScalesCByBeta) {
  std::mt19937 rng(5);
  check({Trans::kNo, Trans::kNo, 9, 11, 0, 2, 1.0f, 0.0f}, rng);
  check({Trans::kNo, Trans::kNo, 9, 11, 0, 2, 1.0f, 0.5f}, rng);
}

TEST_P(GemmThreads, EpilogueAddsBiasAndAppliesRelu) {
  std::mt19937 rng(6);
  for (Trans tb : {Trans::kNo, Trans::kYes}) {
    for (int k : {5, 500}) {
      for (bool relu : {false, true}) {
        const Case t{Trans::kNo, tb, 37, 71, k, 2, 1.0f, 0.5f};
        const Operands o(t, rng);
        const std::vector<float> row_bias = random_vector(t.m, rng);
        const std::vector<float> col_bias = random_vector(t.n, rng);
        Epilogue ep;
        ep.row_bias = row_bias.data();
        ep.col_bias = col_bias.data();
        ep.activation = relu ? Activation::kRelu : Activation::kNone;
        Operands want = o;
        for (int i = 0; i < t.m; ++i) {
          for (int j = 0; j < t.n; ++j) {
            double& e = want.expect[i * t.n + j];
            e += row_bias[i] + col_bias[j];
            if (relu) e = std::max(e, 0.0);
            want.scale[i * t.n + j] += 2.0;
          }
        }
        expect_matches(t, want, run(cx_, t, o, &ep));
      }
    }
  }
}

TEST_P(GemmThreads, DefaultEpilogueIsBitIdenticalToPlainGemm) {
  std::mt19937 rng(7);
  const Case t{Trans::kYes, Trans::kNo, 50, 300, 700, 1, 0.5f, 0.25f};
  const Operands o(t, rng);
  const Epilogue none;
  EXPECT_EQ(run(cx_, t, o), run(cx_, t, o, &none));
}

TEST_P(GemmThreads, EmptyProductLeavesCUntouched) {
  std::vector<float> c(4, kGuard);
  const float a = 1.0f, b = 1.0f;
  gemm(cx_, Trans::kNo, Trans::kNo, 0, 2, 3, 1.0f, &a, 3, &b, 2, 0.0f, c.data(), 2);
  gemm(cx_, Trans::kNo, Trans::kNo, 2, 0, 3, 1.0f, &a, 3, &b, 1, 0.0f, c.data(), 2);
  EXPECT_EQ(c, std::vector<float>(4, kGuard));
}

// Epilogue::rows_done: the reported row ranges tile [0, m) in increasing order, and when a
// range is reported its rows of C already hold their final values (checked against the
// same product run without the hook); per row block, whole-C-at-the-end and edge cases.
struct RowsDoneLog {
  const std::vector<float>* final_c = nullptr;
  const float* c = nullptr;
  int n = 0, ldc = 0;
  std::vector<std::pair<int, int>> calls;
  bool rows_were_final = true;
};

void log_rows_done(void* ctx, int row_begin, int row_end) {
  auto& log = *static_cast<RowsDoneLog*>(ctx);
  log.calls.emplace_back(row_begin, row_end);
  for (int i = row_begin; i < row_end; ++i) {
    for (int j = 0; j < log.n; ++j) {
      const float want = (*log.final_c)[i * log.ldc + j];
      if (log.c[i * log.ldc + j] != want) log.rows_were_final = false;
    }
  }
}

TEST_P(GemmThreads, RowsDoneReportsEachRowOnceInOrderOnceFinal) {
  std::mt19937 rng(12);
  // Many row blocks with one column and one k block (conv col2im's shape), one row block,
  // several k blocks, the direct kernels, k = 0.
  const Case cases[] = {{Trans::kYes, Trans::kNo, 1600, 600, 36, 0, 1.0f, 0.0f},
                        {Trans::kNo, Trans::kNo, 433, 70, 20, 3, 1.0f, 0.5f},
                        {Trans::kNo, Trans::kNo, 30, 300, 50, 0, 1.0f, 0.0f},
                        {Trans::kNo, Trans::kYes, 300, 100, 900, 1, 1.0f, 0.0f},
                        {Trans::kNo, Trans::kNo, 4, 500, 60, 0, 1.0f, 0.0f},
                        {Trans::kNo, Trans::kNo, 50, 20, 0, 0, 1.0f, 0.5f},
                        {Trans::kNo, Trans::kNo, 7, 0, 5, 0, 1.0f, 0.0f}};
  for (const Case& t : cases) {
    const Operands o(t, rng);
    const std::vector<float> final_c = run(cx_, t, o);
    std::vector<float> c = o.c0;
    RowsDoneLog log;
    log.final_c = &final_c;
    log.c = c.data();
    log.n = t.n;
    log.ldc = o.ldc;
    Epilogue ep;
    ep.rows_done = &log_rows_done;
    ep.rows_done_ctx = &log;
    gemm(cx_, t.ta, t.tb, t.m, t.n, t.k, t.alpha, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta,
         c.data(), o.ldc, ep);
    ASSERT_FALSE(log.calls.empty()) << "m=" << t.m;
    int next = 0;
    for (const auto& [begin, end] : log.calls) {
      EXPECT_EQ(begin, next) << "m=" << t.m;
      EXPECT_GT(end, begin) << "m=" << t.m;
      next = end;
    }
    EXPECT_EQ(next, t.m);
    EXPECT_TRUE(log.rows_were_final) << "m=" << t.m << " n=" << t.n << " k=" << t.k;
    EXPECT_EQ(c, final_c);
    // The col2im shape on one thread is reported block by block (on the packed path).
    if (t.m == 1600 && std::get<1>(GetParam()) == 1 && cx_.backend().product == nullptr) {
      EXPECT_GT(log.calls.size(), 1u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, GemmThreads,
                         ::testing::Combine(::testing::ValuesIn(test_isas()),
                                            ::testing::Values(1, 2)),
                         isa_threads_param_name);

class GemmBackend : public ::testing::TestWithParam<Isa> {};

// Every element is summed by one thread in an order fixed by the shape: any thread count
// gives the same bits, so one-thread determinism carries over to two threads.
TEST_P(GemmBackend, ResultIsBitIdenticalForOneAndTwoThreads) {
  std::mt19937 rng(8);
  ThreadPool pool(2);
  const Compute one_thread(GetParam()), two_threads(GetParam(), &pool);
  const Case cases[] = {{Trans::kNo, Trans::kNo, 36, 25 * 256, 600},
                        {Trans::kNo, Trans::kYes, 48, 324, 9 * 256},
                        {Trans::kYes, Trans::kNo, 600, 1600, 36}};
  for (const Case& t : cases) {
    const Operands o(t, rng);
    const std::vector<float> one = run(one_thread, t, o);
    const std::vector<float> again = run(one_thread, t, o);
    const std::vector<float> two = run(two_threads, t, o);
    EXPECT_EQ(0, std::memcmp(one.data(), again.data(), one.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float)));
  }
}

// A backend whose stored products claim the packed path's bits (AVX2: products of ≤ 6 rows
// and one k block go to the row kernel) must give them, so that Conv2d may mix its paths:
// each row of such a product equals the same row of a 13-row product (the packed path), bit
// for bit, for A and Aᵀ, with and without biases and ReLU, alpha ≠ 1 (also negative: −0
// results), beta 0, 1 and other, C wider than the product (nothing past n written), and on
// two threads.
TEST_P(GemmBackend, FewRowProductsHaveThePackedPathsBitsWhereClaimed) {
  const Compute cx(GetParam());
  if (!cx.backend().stored_products_have_packed_bits) {
    GTEST_SKIP() << isa_name(GetParam()) << " does not claim the packed path's bits";
  }
  ThreadPool pool(2);
  const Compute two_threads(GetParam(), &pool);
  struct Variant {
    float alpha, beta;
    bool biases, relu;
  };
  constexpr Variant kVariants[] = {{1.0f, 0.0f, true, true},
                                   {1.0f, 1.0f, true, true},
                                   {0.7f, 0.37f, false, false},
                                   {-1.3f, 0.0f, false, true}};
  std::mt19937 rng(12);
  int checked = 0;
  for (const Trans ta : {Trans::kNo, Trans::kYes})
    for (int m : {1, 2, 5, 6})
      for (int n : {1, 5, 8, 9, 16, 30, 100, 960})
        for (int k : {1, 5, 30, 384}) {
          constexpr int kBig = 13;
          const bool t = ta == Trans::kYes;
          const int lda = t ? kBig : k, ldc = n + 3;
          const std::vector<float> a = random_vector(static_cast<std::size_t>(kBig) * k, rng);
          const std::vector<float> b = random_vector(static_cast<std::size_t>(k) * n, rng);
          const std::vector<float> row_bias = random_vector(kBig, rng);
          const std::vector<float> col_bias = random_vector(n, rng);
          std::vector<float> c0 = random_vector(static_cast<std::size_t>(kBig) * ldc, rng);
          for (int i = 0; i < kBig; ++i) std::fill_n(c0.begin() + i * ldc + n, 3, kGuard);
          for (const Variant& v : kVariants) {
            Epilogue e;
            e.row_bias = v.biases ? row_bias.data() : nullptr;
            e.col_bias = v.biases ? col_bias.data() : nullptr;
            e.activation = v.relu ? Activation::kRelu : Activation::kNone;
            std::vector<float> big = c0;
            // op(A)'s first m rows: A's first m rows, or Aᵀ's first m columns (same lda).
            gemm(cx, ta, Trans::kNo, kBig, n, k, v.alpha, a.data(), lda, b.data(), n, v.beta,
                 big.data(), ldc, e);
            for (int threads : {1, 2}) {
              if (threads == 2 && n < 960) continue;
              std::vector<float> few(c0.begin(), c0.begin() + m * ldc);
              gemm(threads == 1 ? cx : two_threads, ta, Trans::kNo, m, n, k, v.alpha, a.data(), lda,
                   b.data(), n, v.beta, few.data(), ldc, e);
              EXPECT_EQ(0, std::memcmp(few.data(), big.data(), few.size() * sizeof(float)))
                  << "ta " << t << " m " << m << " n " << n << " k " << k << " alpha " << v.alpha
                  << " beta " << v.beta << " threads " << threads;
              ++checked;
            }
          }
        }
  EXPECT_EQ(checked, 2 * 4 * 8 * 4 * 4 + 2 * 4 * 4 * 4);
}

// Two caller threads share one pool: one gets it, the other computes alone (try_run
// fails over), and both get the same bits as a one-thread run.
TEST_P(GemmBackend, ConcurrentCallersOfOnePoolGetTheSameResult) {
  std::mt19937 rng(9);
  const Case t{Trans::kNo, Trans::kNo, 36, 25 * 64, 600};
  const Operands o(t, rng);
  const std::vector<float> want = run(Compute(GetParam()), t, o);
  ThreadPool pool(2);
  const Compute shared(GetParam(), &pool);
  std::vector<float> got[2];
  std::thread callers[2];
  for (int i = 0; i < 2; ++i) {
    callers[i] = std::thread([&, i] {
      for (int rep = 0; rep < 10; ++rep) got[i] = run(shared, t, o);
    });
  }
  for (auto& c : callers) c.join();
  EXPECT_EQ(got[0], want);
  EXPECT_EQ(got[1], want);
}

// A PanelSource that packs op(B) from a stored matrix (B or Bᵀ), as a plain stand-in for
// an implicit operand.
struct StoredB {
  const float* b;
  int ldb;
  bool trans;
};

void pack_stored(const void* ctx, int p0, int kc, int j0, int nr, int width, float* bp) {
  const auto& s = *static_cast<const StoredB*>(ctx);
  for (int kk = 0; kk < kc; ++kk) {
    for (int j = 0; j < width; ++j) {
      const int p = p0 + kk, q = j0 + j;
      bp[kk * width + j] = j >= nr ? 0.0f : s.trans ? s.b[q * s.ldb + p] : s.b[p * s.ldb + q];
    }
  }
}

// The implicit-B entry point equals the naive product on odd shapes (edges of every tile
// and k block, alpha/beta, epilogue), and the explicit GEMM bit for bit where that takes the
// same path (the packed one; on Eigen, Eigen's product of a stored B).
TEST_P(GemmBackend, PanelSourceMatchesNaiveOnOddShapes) {
  std::mt19937 rng(21);
  const Compute cx(GetParam());
  const bool packed = cx.backend().product == nullptr;
  for (const Trans ta : {Trans::kNo, Trans::kYes}) {
    for (const Trans tb : {Trans::kNo, Trans::kYes}) {
      for (const int m : {1, 7, 13, 37}) {
        for (const int n : {1, 17, 33, 70}) {
          for (const int k : {1, 5, 385, 601}) {
            const Case t{ta, tb, m, n, k, 3, 0.5f, k == 5 ? 0.25f : 0.0f};
            const Operands o(t, rng);
            std::vector<float> bias(m);
            for (int i = 0; i < m; ++i) bias[i] = 0.01f * i - 0.1f;
            Epilogue ep;
            ep.row_bias = bias.data();
            ep.activation = n == 33 ? Activation::kRelu : Activation::kNone;
            const StoredB stored{o.b.data(), o.ldb, tb == Trans::kYes};
            const PanelSource src{&pack_stored, &stored};
            std::vector<float> got = o.c0;
            gemm(cx, ta, m, n, k, t.alpha, o.a.data(), o.lda, src, t.beta, got.data(), o.ldc, ep);
            for (int i = 0; i < m; ++i) {
              for (int j = 0; j < o.ldc; ++j) {
                const float g = got[i * o.ldc + j];
                if (j >= n) {
                  ASSERT_EQ(g, kGuard);
                  continue;
                }
                double e = o.expect[i * n + j] + bias[i];
                if (ep.activation == Activation::kRelu) e = std::max(e, 0.0);
                ASSERT_NEAR(g, e, kRelTol * o.scale[i * n + j] + 1e-6)
                    << m << "x" << n << "x" << k << " at " << i << "," << j;
              }
            }
            if (packed ? m > 6 && n > 16 : tb == Trans::kNo) {
              std::vector<float> want = o.c0;
              gemm(cx, ta, tb, m, n, k, t.alpha, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta,
                   want.data(), o.ldc, ep);
              EXPECT_EQ(got, want) << m << "x" << n << "x" << k;
            }
          }
        }
      }
    }
  }
}

TEST_P(GemmBackend, ComputeReportsItsBackendAndThreads) {
  ThreadPool pool(2);
  EXPECT_EQ(Compute(GetParam()).threads(), 1);
  EXPECT_EQ(Compute(GetParam(), &pool).threads(), 2);
  EXPECT_EQ(Compute(GetParam(), &pool).isa(), GetParam());
  EXPECT_STREQ(Compute(GetParam()).backend().name, isa_name(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Backends, GemmBackend, ::testing::ValuesIn(test_isas()), isa_param_name);

}  // namespace
}  // namespace alvinn::nets
