#include "nets/dense.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/nets/backends.h"
#include "tests/nets/gradcheck.h"

namespace alvinn::nets {
namespace {

// The layer's products on every backend this CPU has.
class DenseBackend : public ::testing::TestWithParam<Isa> {};

TEST_P(DenseBackend, HandComputedForward) {
  // W = [[1, 2, 3], [-1, 0, 1]], b = [0.5, -0.5]; x = [1, 1, 2] → [9.5, 0.5].
  Dense d({3, 1, 1}, 2);
  std::vector<float> params = {1, 2, 3, -1, 0, 1, 0.5f, -0.5f};
  d.bind(params);
  Tensor x(1, {3, 1, 1});
  x.data()[0] = 1;
  x.data()[1] = 1;
  x.data()[2] = 2;
  Tensor y(1, d.output_shape());
  StandaloneLayer(d, x.n(), Compute(GetParam())).forward(x, y);
  EXPECT_FLOAT_EQ(y.data()[0], 9.5f);
  EXPECT_FLOAT_EQ(y.data()[1], 0.5f);
}

TEST_P(DenseBackend, GradientsMatchFiniteDifferences) {
  // A 2×2×3 input (flattened implicitly), batch 3.
  Dense d({2, 2, 3}, 4);
  std::vector<float> params(d.param_count());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (auto& p : params) p = u(rng);
  d.bind(params);
  Tensor x(3, {2, 2, 3});
  for (auto& v : x.span()) v = u(rng);
  testing::check_layer_gradients(d, x, "dense", Compute(GetParam()));
}

TEST_P(DenseBackend, FusedReluForwardAndGradients) {
  Dense d({3, 1, 1}, 2, true);
  std::vector<float> params = {1, 2, 3, -1, 0, 1, 0.5f, -5.0f};
  d.bind(params);
  Tensor x(1, {3, 1, 1});
  x.data()[0] = 1;
  x.data()[1] = 1;
  x.data()[2] = 2;
  Tensor y(1, d.output_shape());
  StandaloneLayer(d, x.n(), Compute(GetParam())).forward(x, y);
  EXPECT_FLOAT_EQ(y.data()[0], 9.5f);
  EXPECT_FLOAT_EQ(y.data()[1], 0.0f);  // 1 − 5 rectified
  // Gradients with pre-activations kept away from the kink.
  Dense g({4, 1, 1}, 3, true);
  std::vector<float> gp = {0.5f, -0.2f, 0.3f, 0.1f, -0.4f, 0.2f,  0.6f, -0.3f,
                           0.2f, 0.2f,  0.2f, 0.2f, 0.8f,  -0.9f, 0.1f};
  g.bind(gp);
  Tensor gx(2, {4, 1, 1});
  const float xs[8] = {1.0f, 0.5f, -0.5f, 1.0f, -1.0f, 0.3f, 0.8f, 0.2f};
  std::copy(xs, xs + 8, gx.data());
  testing::check_layer_gradients(g, gx, "dense relu", Compute(GetParam()));
}

TEST(Dense, InitIsSeededAndBounded) {
  Dense d({960, 1, 1}, 5);
  std::vector<float> a(d.param_count()), b(d.param_count());
  std::mt19937_64 r1(42), r2(42);
  d.bind(a);
  d.init(r1, InitKind::kXavier);
  d.bind(b);
  d.init(r2, InitKind::kXavier);
  EXPECT_EQ(a, b);
  const float limit = std::sqrt(6.0f / 965.0f);
  float max_abs = 0;
  for (std::size_t i = 0; i < 960 * 5; ++i) max_abs = std::max(max_abs, std::abs(a[i]));
  EXPECT_LE(max_abs, limit);
  EXPECT_GT(max_abs, 0.9f * limit);
  for (std::size_t i = 960 * 5; i < a.size(); ++i) EXPECT_EQ(a[i], 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Backends, DenseBackend, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
