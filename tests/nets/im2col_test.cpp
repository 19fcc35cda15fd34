#include "nets/im2col.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "nets/compute.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

// Every case on every backend this CPU has (their vector paths and the portable loops).
class Im2Col : public ::testing::TestWithParam<Isa> {
 protected:
  const Compute cx_{GetParam()};
};

TEST_P(Im2Col, PaddedBorderIsZero) {
  ConvGeometry g;
  g.in_c = 1;
  g.in_h = 2;
  g.in_w = 2;
  g.kernel_h = g.kernel_w = 3;
  g.pad_h = g.pad_w = 1;
  ASSERT_TRUE(g.valid());
  ASSERT_EQ(g.out_h(), 2);
  const std::vector<float> x = {1, 2, 3, 4};
  std::vector<float> cols(static_cast<std::size_t>(g.col_rows()) * 4, -1.0f);
  im2col(cx_, g, 1, x.data(), cols.data());
  // Kernel tap (0,0) of output (0,0) reads input (-1,-1): padding.
  EXPECT_EQ(cols[0 * 4 + 0], 0.0f);
  // Tap (1,1) (centre) of output (oh, ow) reads input (oh, ow).
  for (int p = 0; p < 4; ++p) EXPECT_EQ(cols[4 * 4 + p], x[p]);
  // Tap (2,2) of output (0,0) reads input (1,1) = 4; of output (1,1) reads (2,2): padding.
  EXPECT_EQ(cols[8 * 4 + 0], 4.0f);
  EXPECT_EQ(cols[8 * 4 + 3], 0.0f);
}

TEST_P(Im2Col, Col2ImIsTheAdjoint) {
  // <im2col(x), c> == <x, col2im(c)> for every geometry: the backward is exact.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int stride : {1, 2, 3}) {
    for (int pad : {0, 1, 2}) {
      ConvGeometry g;
      g.in_c = 3;
      g.in_h = 7;
      g.in_w = 9;
      g.kernel_h = 3;
      g.kernel_w = 4;
      g.stride_h = stride;
      g.stride_w = stride;
      g.pad_h = g.pad_w = pad;
      ASSERT_TRUE(g.valid());
      const int batch = 2;
      std::vector<float> x(static_cast<std::size_t>(batch) * 3 * 7 * 9);
      const std::size_t ncols =
          static_cast<std::size_t>(g.col_rows()) * batch * g.out_h() * g.out_w();
      std::vector<float> c(ncols), cols(ncols), back(x.size());
      for (auto& v : x) v = u(rng);
      for (auto& v : c) v = u(rng);
      im2col(cx_, g, batch, x.data(), cols.data());
      col2im(cx_, g, batch, c.data(), back.data());
      double lhs = 0, rhs = 0;
      for (std::size_t i = 0; i < ncols; ++i) lhs += static_cast<double>(cols[i]) * c[i];
      for (std::size_t i = 0; i < x.size(); ++i) rhs += static_cast<double>(x[i]) * back[i];
      EXPECT_NEAR(lhs, rhs, testing::kAdjointTol) << "stride " << stride << " pad " << pad;
      // The pixel-major variant is the same adjoint for the transposed column matrix.
      const std::size_t pixels = ncols / g.col_rows();
      std::vector<float> rows(ncols), back_pm(x.size());
      for (std::size_t t = 0; t < static_cast<std::size_t>(g.col_rows()); ++t)
        for (std::size_t q = 0; q < pixels; ++q) rows[q * g.col_rows() + t] = c[t * pixels + q];
      col2im_pixel_major(cx_, g, batch, rows.data(), back_pm.data());
      for (std::size_t i = 0; i < x.size(); ++i)
        EXPECT_NEAR(back_pm[i], back[i], testing::kSumOrderTol);
    }
  }
}

// Element-by-element definitions of im2col and col2im (nets/im2col.h), as plainly as they
// can be written; col2im sums each input pixel's terms in kernel-row, then kernel-column
// order, as the library documents.
std::vector<float> naive_im2col(const ConvGeometry& g, int batch, const std::vector<float>& x) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t cols = static_cast<std::size_t>(batch) * oh * ow;
  std::vector<float> out(static_cast<std::size_t>(g.col_rows()) * cols, -7.0f);
  for (int c = 0; c < g.in_c; ++c)
    for (int i = 0; i < g.kernel_h; ++i)
      for (int j = 0; j < g.kernel_w; ++j)
        for (int n = 0; n < batch; ++n)
          for (int y = 0; y < oh; ++y)
            for (int xx = 0; xx < ow; ++xx) {
              const int iy = y * g.stride_h - g.pad_h + i, ix = xx * g.stride_w - g.pad_w + j;
              const bool inside = iy >= 0 && iy < g.in_h && ix >= 0 && ix < g.in_w;
              const std::size_t row =
                  (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w + j;
              out[row * cols + (static_cast<std::size_t>(n) * oh + y) * ow + xx] =
                  inside
                      ? x[((static_cast<std::size_t>(n) * g.in_c + c) * g.in_h + iy) * g.in_w + ix]
                      : 0.0f;
            }
  return out;
}

std::vector<float> naive_col2im(const ConvGeometry& g, int batch, const std::vector<float>& cols) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t ncols = static_cast<std::size_t>(batch) * oh * ow;
  std::vector<float> dx(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w, 0.0f);
  for (int n = 0; n < batch; ++n)
    for (int c = 0; c < g.in_c; ++c)
      for (int i = 0; i < g.kernel_h; ++i)
        for (int j = 0; j < g.kernel_w; ++j)
          for (int y = 0; y < oh; ++y)
            for (int xx = 0; xx < ow; ++xx) {
              const int iy = y * g.stride_h - g.pad_h + i, ix = xx * g.stride_w - g.pad_w + j;
              if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) continue;
              const std::size_t row =
                  (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w + j;
              dx[((static_cast<std::size_t>(n) * g.in_c + c) * g.in_h + iy) * g.in_w + ix] +=
                  cols[row * ncols + (static_cast<std::size_t>(n) * oh + y) * ow + xx];
            }
  return dx;
}

// col2im_pixel_major's definition: rows[(n·oh + y)·ow + x][tap], summed per input pixel in
// increasing output row, then column.
std::vector<float> naive_col2im_pixel_major(const ConvGeometry& g, int batch,
                                            const std::vector<float>& rows) {
  const int oh = g.out_h(), ow = g.out_w();
  std::vector<float> dx(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w, 0.0f);
  for (int n = 0; n < batch; ++n)
    for (int y = 0; y < oh; ++y)
      for (int xx = 0; xx < ow; ++xx)
        for (int c = 0; c < g.in_c; ++c)
          for (int i = 0; i < g.kernel_h; ++i)
            for (int j = 0; j < g.kernel_w; ++j) {
              const int iy = y * g.stride_h - g.pad_h + i, ix = xx * g.stride_w - g.pad_w + j;
              if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) continue;
              const std::size_t tap =
                  (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w + j;
              const std::size_t pixel = (static_cast<std::size_t>(n) * oh + y) * ow + xx;
              dx[((static_cast<std::size_t>(n) * g.in_c + c) * g.in_h + iy) * g.in_w + ix] +=
                  rows[pixel * g.col_rows() + tap];
            }
  return dx;
}

// Widths around the vectorised short-row path's limits (input row ≤ 32, output row ≤ 16,
// kernel width ≤ 16) and past them, every stride and padding up to the kernel, odd heights,
// 2–24 channels.
TEST_P(Im2Col, AllPathsEqualTheNaiveDefinitionBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int checked = 0;
  for (int in_w : {1, 3, 5, 14, 16, 17, 31, 32, 33, 40})
    for (int kernel_w : {1, 2, 3, 5, 16, 17})
      for (int stride : {1, 2, 3})
        for (int pad : {0, 1, 2, 4}) {
          ConvGeometry g;
          // 2–24 channels: col2im sums channels in fours, the rest one by one; the
          // pixel-major one adds whole vectors of 16 and a masked rest.
          constexpr int kChannels[] = {2, 5, 9, 16, 17, 24};
          g.in_c = kChannels[(in_w + kernel_w + stride + pad) % 6];
          g.in_h = 5;
          g.in_w = in_w;
          g.kernel_h = 3;
          g.kernel_w = kernel_w;
          g.stride_h = 2;
          g.stride_w = stride;
          g.pad_h = 1;
          g.pad_w = pad;
          if (!g.valid() || g.out_w() < 1 || g.out_h() < 1) continue;
          // Batch 1 and 3 (the vector paths' whole-vector stores stop at the buffer's end).
          const int batch = (in_w + kernel_w + stride + pad) % 2 == 0 ? 3 : 1;
          std::vector<float> x(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w);
          for (auto& v : x) v = u(rng);
          const std::size_t ncols =
              static_cast<std::size_t>(g.col_rows()) * batch * g.out_h() * g.out_w();
          // The outputs get a band of sentinels after their end, which must stay untouched.
          constexpr std::size_t kGuard = 16;
          constexpr float kSentinel = -7.25f;
          const auto intact = [&](const std::vector<float>& v, std::size_t size) {
            return std::all_of(v.begin() + static_cast<std::ptrdiff_t>(size), v.end(),
                               [&](float e) { return e == kSentinel; });
          };
          std::vector<float> cols(ncols + kGuard, kSentinel), c(ncols),
              back(x.size() + kGuard, kSentinel);
          std::fill_n(cols.begin(), ncols, 5.0f);
          std::fill_n(back.begin(), x.size(), 9.0f);
          for (auto& v : c) v = u(rng);
          im2col(cx_, g, batch, x.data(), cols.data());
          col2im(cx_, g, batch, c.data(), back.data());
          ASSERT_TRUE(intact(cols, ncols) && intact(back, x.size()))
              << "wrote past the end: in_w " << in_w << " kw " << kernel_w << " s " << stride
              << " p " << pad;
          cols.resize(ncols);
          back.resize(x.size());
          const std::vector<float> want_cols = naive_im2col(g, batch, x);
          const std::vector<float> want_back = naive_col2im(g, batch, c);
          // The same numbers read as the pixel-major (transposed) layout.
          std::vector<float> back_pm(x.size() + kGuard, kSentinel);
          std::fill_n(back_pm.begin(), x.size(), 9.0f);
          col2im_pixel_major(cx_, g, batch, c.data(), back_pm.data());
          ASSERT_TRUE(intact(back_pm, x.size()))
              << "pixel-major wrote past the end: in_w " << in_w << " kw " << kernel_w << " s "
              << stride << " p " << pad;
          back_pm.resize(x.size());
          ASSERT_EQ(back_pm, naive_col2im_pixel_major(g, batch, c))
              << "pixel-major in_w " << in_w << " kw " << kernel_w << " s " << stride << " p "
              << pad;
          // Pixel-major dX from rows with (i, j, c) columns: the same numbers, moved.
          {
            const int taps = g.kernel_h * g.kernel_w, plane = g.in_h * g.in_w;
            std::vector<float> c_ijc(c.size()), back_nhwc(x.size(), 9.0f);
            for (std::size_t p = 0; p < c.size() / g.col_rows(); ++p)
              for (int ch = 0; ch < g.in_c; ++ch)
                for (int t = 0; t < taps; ++t)
                  c_ijc[p * g.col_rows() + t * g.in_c + ch] = c[p * g.col_rows() + ch * taps + t];
            col2im_pixel_major_to_pixel_major(cx_, g, batch, c_ijc.data(), back_nhwc.data());
            for (int s = 0; s < batch; ++s)
              for (int ch = 0; ch < g.in_c; ++ch)
                for (int q = 0; q < plane; ++q)
                  ASSERT_EQ(back_nhwc[(static_cast<std::size_t>(s) * plane + q) * g.in_c + ch],
                            back_pm[(static_cast<std::size_t>(s) * g.in_c + ch) * plane + q])
                      << "to pixel-major in_w " << in_w << " kw " << kernel_w << " s " << stride
                      << " p " << pad;
          }
          ASSERT_EQ(cols, want_cols)
              << "in_w " << in_w << " kw " << kernel_w << " s " << stride << " p " << pad;
          ASSERT_EQ(back, want_back)
              << "in_w " << in_w << " kw " << kernel_w << " s " << stride << " p " << pad;
          ++checked;
        }
  EXPECT_GT(checked, 300);
}

INSTANTIATE_TEST_SUITE_P(Backends, Im2Col, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
