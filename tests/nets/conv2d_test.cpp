#include "nets/conv2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "nets/conv_direct.h"
#include "nets/gemm.h"
#include "nets/im2col_pack.h"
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
};

// Runs Conv2d (im2col + GEMM) and the direct reference on the same random data and
// compares y, dx, dW and db.
void check_against_direct(const ConvCase& cc) {
  ConvGeometry g;
  g.in_c = cc.in_c;
  g.in_h = 7;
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
  std::vector<float> params(conv.param_count()), grads(conv.param_count());
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (auto& p : params) p = u(rng);
  conv.bind(params, grads);

  Tensor x(cc.batch, {g.in_c, g.in_h, g.in_w});
  for (auto& v : x.span()) v = u(rng);
  Tensor y(cc.batch, conv.output_shape()), dy(cc.batch, conv.output_shape());
  Tensor dx(cc.batch, x.shape());
  for (auto& v : dy.span()) v = u(rng);
  AlignedBuffer scratch(conv.scratch_floats(cc.batch));
  conv.forward(x, y, scratch.data());
  conv.backward(x, y, dy, &dx, scratch.data());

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

TEST(Conv2d, MatchesDirectConvolutionOnOddShapes) {
  for (int stride : {1, 2, 3})
    for (int pad : {0, 1, 2})
      for (int batch : {1, 3})
        for (int in_c : {1, 3}) check_against_direct({in_c, 3, stride, pad, batch, 5});
}

TEST(Conv2d, FusedReluMatchesDirectConvolutionThenRelu) {
  for (int stride : {1, 2})
    for (int batch : {1, 3}) check_against_direct({3, 3, stride, 1, batch, 6, true});
  check_against_direct({3, 1, 1, 0, 1, 4, true});
}

TEST(Conv2d, MatchesDirectConvolutionForOtherKernels) {
  for (int kernel : {1, 2, 5})
    for (int batch : {1, 3}) {
      check_against_direct({3, kernel, 1, 0, batch, 4});
      check_against_direct({3, kernel, 2, kernel > 2 ? 2 : 0, batch, 4});
    }
}

// Rows wider than the implicit panels' vector path: columns materialised by im2col.
TEST(Conv2d, MatchesDirectConvolutionOnWideRows) {
  for (int pad : {0, 2})
    for (int batch : {1, 3}) {
      check_against_direct({2, 5, 2, pad, batch, 7, true, 41});
      check_against_direct({2, 3, 1, pad == 0 ? 0 : 1, batch, 5, false, 33});
    }
}

// The direct kernels (nets/conv_direct.h) over the channel counts that fill, split and
// overflow their 16-lane vectors (64 is the most they take; 65 goes back to the GEMM) and
// over output rows that their pixel pieces divide or overlap.
TEST(Conv2d, DirectKernelsMatchOverChannelCountsAndRowWidths) {
  for (int out_c : {1, 15, 16, 17, 24, 36, 48, 64, 65})
    for (int kernel : {2, 3, 5, 7})
      for (int stride : {1, 2}) {
        const bool relu = (out_c + kernel) % 2 == 0;
        check_against_direct({3, kernel, stride, 0, 3, out_c, relu, 31});
        check_against_direct({2, kernel, stride, 0, 1, out_c, !relu, 14});
      }
}

#if defined(__AVX512F__)
TEST(Conv2d, BuiltinCnnLayersTakeTheDirectKernels) {
  // conv 5x5 24 s2 → conv 5x5 36 s2 → conv 3x3 48 on 3×30×32 (nets/arch.cpp).
  const ConvGeometry layers[] = {{3, 30, 32, 24, 5, 5, 2, 2, 0, 0},
                                 {24, 13, 14, 36, 5, 5, 2, 2, 0, 0},
                                 {36, 5, 5, 48, 3, 3, 1, 1, 0, 0}};
  for (const ConvGeometry& g : layers) {
    EXPECT_TRUE(direct_forward_supported(g)) << g.in_c;
    EXPECT_TRUE(direct_weight_grad_supported(g)) << g.in_c;
  }
  ConvGeometry padded = layers[2];
  padded.pad_h = padded.pad_w = 1;
  EXPECT_FALSE(direct_forward_supported(padded));
  EXPECT_FALSE(direct_weight_grad_supported(padded));
}
#endif

// The direct kernels give the im2col GEMM's bits (same k blocks, same operations), so the
// built-in models train exactly as they did on the GEMM path.
TEST(Conv2d, DirectKernelsGiveTheGemmBits) {
  const ConvGeometry layers[] = {{3, 30, 32, 24, 5, 5, 2, 2, 0, 0},
                                 {24, 13, 14, 36, 5, 5, 2, 2, 0, 0},
                                 {36, 5, 5, 48, 3, 3, 1, 1, 0, 0},
                                 {5, 9, 31, 20, 3, 3, 2, 1, 0, 0}};
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (const ConvGeometry& g : layers) {
    for (int batch : {1, 7, 64}) {
      if (!direct_forward_supported(g) || !direct_weight_grad_supported(g)) continue;
      const int k = g.col_rows(), pixels = g.out_h() * g.out_w(), cols = batch * pixels;
      std::vector<float> x(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w);
      std::vector<float> w(static_cast<std::size_t>(g.out_c) * k), bias(g.out_c);
      std::vector<float> dy_pm(static_cast<std::size_t>(cols) * g.out_c);
      for (auto* v : {&x, &w, &bias, &dy_pm})
        for (auto& e : *v) e = u(rng);
      // Forward: direct vs GEMM on implicit panels, channel-major (O × N·P) → NCHW.
      std::vector<float> rows(static_cast<std::size_t>(cols) * g.out_c), y(rows.size());
      conv_forward_direct(g, batch, x.data(), w.data(), bias.data(), true, rows.data(), y.data());
      const Im2colInput in{&g, batch, x.data()};
      Epilogue e;
      e.row_bias = bias.data();
      e.activation = Activation::kRelu;
      std::vector<float> cm(rows.size()), y_gemm(rows.size());
      gemm(Trans::kNo, g.out_c, cols, k, 1.0f, w.data(), k, im2col_panels(in), 0.0f, cm.data(),
           cols, e);
      for (int s = 0; s < batch; ++s)
        for (int o = 0; o < g.out_c; ++o)
          for (int p = 0; p < pixels; ++p)
            y_gemm[(static_cast<std::size_t>(s) * g.out_c + o) * pixels + p] =
                cm[static_cast<std::size_t>(o) * cols + s * pixels + p];
      EXPECT_EQ(0, std::memcmp(y.data(), y_gemm.data(), y.size() * sizeof(float)))
          << "forward c" << g.in_c << " n" << batch;
      // Weight gradient: direct vs dY_cm · columnsᵀ on implicit transposed panels.
      std::vector<float> dw(w.size()), dw_gemm(w.size()), dy_cm(dy_pm.size());
      for (int q = 0; q < cols; ++q)
        for (int o = 0; o < g.out_c; ++o)
          dy_cm[static_cast<std::size_t>(o) * cols + q] =
              dy_pm[static_cast<std::size_t>(q) * g.out_c + o];
      conv_weight_grad_direct(g, batch, x.data(), dy_pm.data(), dw.data());
      gemm(Trans::kNo, g.out_c, k, cols, 1.0f, dy_cm.data(), cols, im2col_panels_transposed(in),
           0.0f, dw_gemm.data(), k, Epilogue{});
      EXPECT_EQ(0, std::memcmp(dw.data(), dw_gemm.data(), dw.size() * sizeof(float)))
          << "dW c" << g.in_c << " n" << batch;
    }
  }
}

// One and two threads give the same bits (the direct kernels split samples or kernel rows
// between threads; each output is one thread's sum).
TEST(Conv2d, OneAndTwoThreadsAreBitIdentical) {
  ConvGeometry g{24, 13, 14, 36, 5, 5, 2, 2, 0, 0};
  const int batch = 16;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Conv2d conv(g, true);
  std::vector<float> params(conv.param_count()), grads(conv.param_count());
  for (auto& p : params) p = u(rng);
  conv.bind(params, grads);
  Tensor x(batch, {g.in_c, g.in_h, g.in_w}), dy(batch, conv.output_shape());
  for (auto& v : x.span()) v = u(rng);
  for (auto& v : dy.span()) v = u(rng);
  std::vector<float> out[2];
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    Tensor y(batch, conv.output_shape()), dx(batch, x.shape());
    AlignedBuffer scratch(conv.scratch_floats(batch));
    conv.forward(x, y, scratch.data());
    conv.backward(x, y, dy, &dx, scratch.data());
    auto& o = out[threads - 1];
    o.assign(y.span().begin(), y.span().end());
    o.insert(o.end(), dx.span().begin(), dx.span().end());
    o.insert(o.end(), grads.begin(), grads.end());
  }
  set_num_threads(1);
  ASSERT_EQ(out[0].size(), out[1].size());
  EXPECT_EQ(0, std::memcmp(out[0].data(), out[1].data(), out[0].size() * sizeof(float)));
}

TEST(Conv2d, HandComputedForward) {
  // 1×3×3 input 1..9, one 2×2 kernel of ones, bias 0.5, stride 1: sums of 2×2 windows.
  ConvGeometry g;
  g.in_c = 1;
  g.in_h = 3;
  g.in_w = 3;
  g.kernel_h = g.kernel_w = 2;
  Conv2d conv(g);
  std::vector<float> params = {1, 1, 1, 1, 0.5f}, grads(5);
  conv.bind(params, grads);
  Tensor x(1, {1, 3, 3});
  for (int i = 0; i < 9; ++i) x.data()[i] = static_cast<float>(i + 1);
  Tensor y(1, conv.output_shape());
  AlignedBuffer scratch(conv.scratch_floats(1));
  conv.forward(x, y, scratch.data());
  EXPECT_FLOAT_EQ(y.at(0, 0, 0, 0), 1 + 2 + 4 + 5 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 0, 1), 2 + 3 + 5 + 6 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 1, 0), 4 + 5 + 7 + 8 + 0.5f);
  EXPECT_FLOAT_EQ(y.at(0, 0, 1, 1), 5 + 6 + 8 + 9 + 0.5f);
}

}  // namespace
}  // namespace alvinn::nets
