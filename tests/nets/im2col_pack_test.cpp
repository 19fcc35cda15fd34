#include "nets/im2col_pack.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "nets/backend.h"
#include "nets/gemm.h"
#include "nets/im2col.h"
#include "nets/thread_pool.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

// Every case on every backend this CPU has: its own packers where it has them, the portable
// ones otherwise.
class Im2ColPanels : public ::testing::TestWithParam<Isa> {
 protected:
  const Compute cx_{GetParam()};
};

std::vector<float> random_vector(std::size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(size);
  for (auto& x : v) x = u(rng);
  return v;
}

// Odd geometries: strides 1–3, paddings 0–2, non-square kernels and images; rows of 9, 16,
// 17, 20 and 32 floats (the vector paths, one and two registers per row, at their limits)
// and of 37 (scalar forward). Then shapes that give more than eight runs per panel half
// (the general vector loops): output rows of 1–2 pixels, and kernels 1 and 2 taps wide.
std::vector<ConvGeometry> odd_geometries() {
  std::vector<ConvGeometry> out;
  const auto add = [&](int width, int kh, int kw, int stride, int pad) {
    ConvGeometry g;
    g.in_c = 3;
    g.in_h = 7;
    g.in_w = width;
    g.out_c = 13;
    g.kernel_h = kh;
    g.kernel_w = kw;
    g.stride_h = stride;
    g.stride_w = stride == 3 ? 2 : stride;
    g.pad_h = pad;
    g.pad_w = pad == 2 ? 1 : pad;
    if (g.valid()) out.push_back(g);
  };
  for (int width : {9, 16, 17, 20, 32, 37}) {
    for (int stride : {1, 2, 3}) {
      for (int pad : {0, 1, 2}) add(width, 3, 5, stride, pad);
    }
  }
  for (int stride : {1, 2}) {
    add(6, 3, 5, stride, 0);   // out_w 1–2: 16+ pixel runs per panel
    add(11, 2, 2, stride, 0);  // 2-tap kernel rows: 9+ tap runs in a half
    add(11, 1, 1, stride, 0);  // 1×1 taps of 3 channels
  }
  return out;
}

// Every panel the packer hands out equals the matching slice of the materialised column
// matrix, zero-padded past the edge.
TEST_P(Im2ColPanels, EqualTheMaterialisedColumns) {
  const int width = gemm_panel_width(cx_);
  for (const ConvGeometry& g : odd_geometries()) {
    for (int batch : {1, 3}) {
      const int k = g.col_rows();
      const int cols = batch * g.out_h() * g.out_w();
      const auto x = random_vector(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w, 5);
      std::vector<float> columns(static_cast<std::size_t>(k) * cols);
      im2col(cx_, g, batch, x.data(), columns.data());
      const Im2colInput in{&g, batch, x.data()};
      const PanelSource fwd = im2col_panels(cx_, in);
      const PanelSource tr = im2col_panels_transposed(cx_, in);
      alignas(64) static float panel[64 * 1024];
      // Forward: rows = taps, lanes = columns; odd panel starts and depths.
      for (int j0 = 0; j0 < cols; j0 += width - 3) {
        for (int p0 : {0, 1, k / 2}) {
          const int kc = std::min(k - p0, 17);
          const int nr = std::min(width, cols - j0);
          fwd.pack(fwd.ctx, p0, kc, j0, nr, width, panel);
          for (int kk = 0; kk < kc; ++kk) {
            for (int j = 0; j < width; ++j) {
              const float want = j < nr ? columns[(p0 + kk) * cols + j0 + j] : 0.0f;
              ASSERT_EQ(panel[kk * width + j], want) << "tap " << p0 + kk << " col " << j0 + j;
            }
          }
        }
      }
      // Transposed: rows = columns (pixels), lanes = taps; odd starts, every tap panel.
      for (int j0 = 0; j0 < k; j0 += width - 5) {
        for (int p0 : {0, 1, cols / 2}) {
          const int kc = std::min(cols - p0, 19);
          const int nr = std::min(width, k - j0);
          tr.pack(tr.ctx, p0, kc, j0, nr, width, panel);
          for (int kk = 0; kk < kc; ++kk) {
            for (int j = 0; j < width; ++j) {
              const float want = j < nr ? columns[(j0 + j) * cols + p0 + kk] : 0.0f;
              ASSERT_EQ(panel[kk * width + j], want)
                  << g.in_w << "w s" << g.stride_w << " p" << g.pad_w << " col " << p0 + kk
                  << " tap " << j0 + j;
            }
          }
        }
      }
    }
  }
}

// The implicit GEMM equals a double-precision product with the materialised columns, and
// the explicit GEMM bit for bit where that takes the same path (the packed one, same k
// order; on Eigen, Eigen's product of the stored columns), with the fused epilogue, on 1 and
// 2 threads.
TEST_P(Im2ColPanels, ImplicitGemmEqualsExplicitGemm) {
  ThreadPool pool(2);
  const bool packed = cx_.backend().product == nullptr;
  for (const ConvGeometry& g : odd_geometries()) {
    for (int batch : {1, 4}) {
      for (int threads : {1, 2}) {
        const Compute cx(GetParam(), threads == 2 ? &pool : nullptr);
        const int m = g.out_c;
        const int k = g.col_rows();
        const int cols = batch * g.out_h() * g.out_w();
        const auto x = random_vector(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w, 6);
        const auto w = random_vector(static_cast<std::size_t>(m) * k, 7);
        const auto bias = random_vector(m, 8);
        std::vector<float> columns(static_cast<std::size_t>(k) * cols);
        im2col(cx, g, batch, x.data(), columns.data());
        Epilogue ep;
        ep.row_bias = bias.data();
        ep.activation = Activation::kRelu;
        std::vector<float> want(static_cast<std::size_t>(m) * cols), got(want.size(), -7.0f);
        const Im2colInput in{&g, batch, x.data()};
        gemm(cx, Trans::kNo, m, cols, k, 1.0f, w.data(), k, im2col_panels(cx, in), 0.0f, got.data(),
             cols, ep);
        // Reference in double: the explicit gemm may take a direct kernel for thin shapes.
        for (int i = 0; i < m; ++i) {
          for (int j = 0; j < cols; ++j) {
            double s = 0.0, mag = 0.0;
            for (int p = 0; p < k; ++p) {
              s += double{w[i * k + p]} * columns[p * cols + j];
              mag += std::abs(double{w[i * k + p]} * columns[p * cols + j]);
            }
            s = std::max(s + bias[i], 0.0);
            ASSERT_NEAR(got[i * cols + j], s, testing::kProductRelTol * (mag + 1.0))
                << i << "," << j;
          }
        }
        if (!packed || (m > 6 && cols > 16)) {
          gemm(cx, Trans::kNo, Trans::kNo, m, cols, k, 1.0f, w.data(), k, columns.data(), cols,
               0.0f, want.data(), cols, ep);
          EXPECT_EQ(got, want);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Im2ColPanels, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
