#include "nets/transpose.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "nets/compute.h"
#include "tests/nets/backends.h"

namespace alvinn::nets {
namespace {

class Transpose : public ::testing::TestWithParam<Isa> {};

// Every element of the definition, exactly, with and without a ReLU mask, on shapes that
// fill, split and miss the 16 × 16 and 8 × 8 register blocks; nothing outside the result is
// written; on every backend.
TEST_P(Transpose, EqualsTheDefinitionAndWritesNothingElse) {
  const Compute cx(GetParam());
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int rows : {1, 5, 16, 17, 24, 36})
    for (int cols : {1, 9, 16, 25, 33, 182})
      for (bool masked : {false, true}) {
        const int lds = cols + 3, ldd = rows + 2;
        std::vector<float> src(static_cast<std::size_t>(rows) * lds), keep(src.size());
        for (auto& v : src) v = u(rng);
        for (auto& v : keep) v = u(rng);
        constexpr float kUntouched = 1234.5f;
        std::vector<float> dst(static_cast<std::size_t>(cols + 1) * ldd, kUntouched);
        transpose(cx, src.data(), lds, rows, cols, dst.data(), ldd, masked ? keep.data() : nullptr);
        for (int j = 0; j <= cols; ++j) {
          for (int i = 0; i < ldd; ++i) {
            const float got = dst[static_cast<std::size_t>(j) * ldd + i];
            if (i >= rows || j == cols) {
              ASSERT_EQ(got, kUntouched) << rows << "x" << cols << " padding written";
              continue;
            }
            const std::size_t at = static_cast<std::size_t>(i) * lds + j;
            const float want = !masked || keep[at] > 0.0f ? src[at] : 0.0f;
            ASSERT_EQ(got, want) << rows << "x" << cols << " masked " << masked << " at " << i
                                 << "," << j;
          }
        }
      }
}

INSTANTIATE_TEST_SUITE_P(Backends, Transpose, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
