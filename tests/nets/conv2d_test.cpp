#include "nets/conv2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "nets/thread_pool.h"
#include "tests/nets/backends.h"
#include "tests/nets/reference_conv.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

using testing::kGemmAbsTol;
using testing::kGemmRelTol;

void expect_close(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), kGemmAbsTol + kGemmRelTol * std::abs(want)) << what;
}

struct ConvCase {
  int in_c, kernel, stride, pad, batch, out_c;
  bool relu = false;  // fused ReLU: compared with max(0, direct)
  int in_w = 9;       // > 32: the materialised-columns path (see implicit_im2col_is_fast)
  int in_h = 7;
};

// Runs Conv2d (its plan on backend isa) and the direct reference on the same random data and
// compares y, dx, dW and db.
// With threads > 1 the GEMM and the direct kernels may split the work; *out (if given)
// receives y, dx and the gradients.
void check_against_direct(Isa isa, const ConvCase& cc, int threads = 1,
                          std::vector<float>* out = nullptr) {
  ConvGeometry g;
  g.in_c = cc.in_c;
  g.in_h = cc.in_h;
  g.in_w = cc.in_w;
  g.out_c = cc.out_c;
  g.kernel_h = g.kernel_w = cc.kernel;
  g.stride_h = g.stride_w = cc.stride;
  g.pad_h = g.pad_w = cc.pad;
  if (!g.valid()) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "c%d k%d s%d p%d n%d w%d", cc.in_c, cc.kernel, cc.stride, cc.pad,
                cc.batch, cc.in_w);
  const std::string label = buf;
  Conv2d conv(g, cc.relu);
  std::vector<float> params(conv.param_count());
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (auto& p : params) p = u(rng);
  conv.bind(params);

  Tensor x(cc.batch, {g.in_c, g.in_h, g.in_w});
  for (auto& v : x.span()) v = u(rng);
  Tensor y(cc.batch, conv.output_shape()), dy(cc.batch, conv.output_shape());
  Tensor dx(cc.batch, x.shape());
  for (auto& v : dy.span()) v = u(rng);
  ThreadPool pool(threads);
  StandaloneLayer run(conv, cc.batch, Compute(isa, &pool));
  run.forward(x, y);
  run.backward(x, y, dy, &dx);
  const std::vector<float> grads(run.grads().begin(), run.grads().end());
  if (out != nullptr) {
    out->assign(y.span().begin(), y.span().end());
    out->insert(out->end(), dx.span().begin(), dx.span().end());
    out->insert(out->end(), grads.begin(), grads.end());
  }

  const std::vector<float> xv(x.span().begin(), x.span().end());
  const std::vector<float> dyv(dy.span().begin(), dy.span().end());
  auto ref_y = testing::direct_conv_forward(g, cc.batch, xv, params);
  std::vector<float> dy_ref = dyv;
  if (cc.relu) {
    // Through a ReLU: y = max(0, z), dL/dz = dy · [z > 0].
    for (std::size_t i = 0; i < ref_y.size(); ++i) {
      if (ref_y[i] <= 0.0) dy_ref[i] = 0.0f;
      ref_y[i] = std::max(0.0, ref_y[i]);
    }
  }
  std::vector<double> ref_dx, ref_dp;
  testing::direct_conv_backward(g, cc.batch, xv, params, dy_ref, ref_dx, ref_dp);
  ASSERT_EQ(ref_y.size(), y.size());
  for (std::size_t i = 0; i < ref_y.size(); ++i) expect_close(y.data()[i], ref_y[i], label + " y");
  for (std::size_t i = 0; i < ref_dx.size(); ++i)
    expect_close(dx.data()[i], ref_dx[i], label + " dx");
  for (std::size_t i = 0; i < ref_dp.size(); ++i)
    expect_close(grads[i], ref_dp[i], label + " dW/db");
}

// Every case on every backend this CPU has (their direct kernels and GEMM paths).
class Conv2dBackend : public ::testing::TestWithParam<Isa> {
 protected:
  void check(const ConvCase& cc) const { check_against_direct(GetParam(), cc); }
};

TEST_P(Conv2dBackend, MatchesDirectConvolutionOnOddShapes) {
  for (int stride : {1, 2, 3})
    for (int pad : {0, 1, 2})
      for (int batch : {1, 3})
        for (int in_c : {1, 3}) check({in_c, 3, stride, pad, batch, 5});
}

TEST_P(Conv2dBackend, FusedReluMatchesDirectConvolutionThenRelu) {
  for (int stride : {1, 2})
    for (int batch : {1, 3}) check({3, 3, stride, 1, batch, 6, true});
  check({3, 1, 1, 0, 1, 4, true});
}

TEST_P(Conv2dBackend, MatchesDirectConvolutionForOtherKernels) {
  for (int kernel : {1, 2, 5})
    for (int batch : {1, 3}) {
      check({3, kernel, 1, 0, batch, 4});
      check({3, kernel, 2, kernel > 2 ? 2 : 0, batch, 4});
    }
}

// Rows wider than the implicit panels' vector path: columns materialised by im2col.
TEST_P(Conv2dBackend, MatchesDirectConvolutionOnWideRows) {
  for (int pad : {0, 2})
    for (int batch : {1, 3}) {
      check({2, 5, 2, pad, batch, 7, true, 41});
      check({2, 3, 1, pad == 0 ? 0 : 1, batch, 5, false, 33});
    }
}

// The direct kernels (nets/conv_direct.h) over the channel counts that fill, split and
// overflow their 16-lane vectors (64 is the most they take, and the weight gradient not with
// 7-tap kernels above 48; 65 goes back to the GEMM) and over output rows that their pixel
// pieces divide or overlap.
TEST_P(Conv2dBackend, DirectKernelsMatchOverChannelCountsAndRowWidths) {
  for (int out_c : {1, 15, 16, 17, 24, 36, 48, 64, 65})
    for (int kernel : {2, 3, 5, 7})
      for (int stride : {1, 2}) {
        const bool relu = (out_c + kernel) % 2 == 0;
        check({3, kernel, stride, 0, 3, out_c, relu, 31});
        check({2, kernel, stride, 0, 1, out_c, !relu, 14});
      }
  // Stride 3: the forward takes the GEMM, the weight gradient the direct kernel (its ReLU
  // mask then comes from y, not from the direct forward's rows).
  for (int out_c : {7, 36}) check({3, 3, 3, 0, 3, out_c, true, 14});
}

// Products big enough to run on two threads (the direct kernels split samples or kernel
// rows; the GEMM column blocks) against the reference, and bit-identical to one thread.
TEST_P(Conv2dBackend, TwoThreadsMatchTheReferenceAndOneThreadBitForBit) {
  // conv2 of the built-in CNN, an odd batch (samples split 7 + 8), 60 weight-gradient tiles.
  const ConvCase cc{24, 5, 2, 0, 15, 36, true, 14, 13};
  std::vector<float> one, two;
  check_against_direct(GetParam(), cc, 1, &one);
  check_against_direct(GetParam(), cc, 2, &two);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float)));
}

TEST_P(Conv2dBackend, HandComputedForward) {
  // 1×3×3 input 1..9, one 2×2 kernel of ones, bias 0.5, stride 1: sums of 2×2 windows.
  ConvGeometry g;
  g.in_c = 1;
  g.in_h = 3;
  g.in_w = 3;
  g.kernel_h = g.kernel_w = 2;
  Conv2d conv(g);
  std::vector<float> params = {1, 1, 1, 1, 0.5f};
  conv.bind(params);
  Tensor x(1, {1, 3, 3});
  for (int i = 0; i < 9; ++i) x.data()[i] = static_cast<float>(i + 1);
  Tensor y(1, conv.output_shape());
  StandaloneLayer(conv, 1, Compute(GetParam())).forward(x, y);
  EXPECT_FLOAT_EQ(y.at(0, 0, 0, 0), 1 + 2 + 4 + 5 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 0, 1), 2 + 3 + 5 + 6 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 1, 0), 4 + 5 + 7 + 8 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 1, 1), 5 + 6 + 8 + 9 + 0.5f);
}

INSTANTIATE_TEST_SUITE_P(Backends, Conv2dBackend, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
