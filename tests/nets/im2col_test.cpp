#include "nets/im2col.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace alvinn::nets {
namespace {

TEST(Im2Col, PaddedBorderIsZero) {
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
  im2col(g, 1, x.data(), cols.data());
  // Kernel tap (0,0) of output (0,0) reads input (-1,-1): padding.
  EXPECT_EQ(cols[0 * 4 + 0], 0.0f);
  // Tap (1,1) (centre) of output (oh, ow) reads input (oh, ow).
  for (int p = 0; p < 4; ++p) EXPECT_EQ(cols[4 * 4 + p], x[p]);
  // Tap (2,2) of output (0,0) reads input (1,1) = 4; of output (1,1) reads (2,2): padding.
  EXPECT_EQ(cols[8 * 4 + 0], 4.0f);
  EXPECT_EQ(cols[8 * 4 + 3], 0.0f);
}

TEST(Im2Col, Col2ImIsTheAdjoint) {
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
      im2col(g, batch, x.data(), cols.data());
      col2im(g, batch, c.data(), back.data());
      double lhs = 0, rhs = 0;
      for (std::size_t i = 0; i < ncols; ++i) lhs += static_cast<double>(cols[i]) * c[i];
      for (std::size_t i = 0; i < x.size(); ++i) rhs += static_cast<double>(x[i]) * back[i];
      EXPECT_NEAR(lhs, rhs, 1e-3) << "stride " << stride << " pad " << pad;
    }
  }
}

}  // namespace
}  // namespace alvinn::nets
