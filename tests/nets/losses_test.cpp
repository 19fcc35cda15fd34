#include "nets/losses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

using LossFn = std::function<double(const Tensor&, const float*, Tensor*, const float*, int)>;

// Central differences of the loss w.r.t. every output vs. the analytic gradient.
void check_loss_gradient(const LossFn& loss, Tensor out, const std::vector<float>& targets,
                         const std::vector<float>* weights, const char* name) {
  Tensor grad(out.n(), out.shape());
  const float* w = weights != nullptr ? weights->data() : nullptr;
  loss(out, targets.data(), &grad, w, 0);
  const float h = testing::kFdStep;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float keep = out.data()[i];
    out.data()[i] = keep + h;
    const double plus = loss(out, targets.data(), nullptr, w, 0);
    out.data()[i] = keep - h;
    const double minus = loss(out, targets.data(), nullptr, w, 0);
    out.data()[i] = keep;
    const double numeric = (plus - minus) / (2.0 * h);
    const double analytic = grad.data()[i];
    EXPECT_LE(std::abs(analytic - numeric) / std::max(1e-2, std::abs(analytic) + std::abs(numeric)),
              testing::kFdRelTol)
        << name << " output " << i << ": analytic " << analytic << " numeric " << numeric;
  }
}

Tensor random_outputs(int n, int k, unsigned seed) {
  Tensor t(n, {k, 1, 1});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  for (auto& v : t.span()) v = u(rng);
  return t;
}

TEST(SoftmaxCrossEntropy, HandComputedValue) {
  // Logits (0, ln 3): softmax (1/4, 3/4); target (1/2, 1/2) → −½ ln ¼ − ½ ln ¾.
  Tensor z(1, {2, 1, 1});
  z.data()[0] = 0.0f;
  z.data()[1] = std::log(3.0f);
  const float t[2] = {0.5f, 0.5f};
  Tensor g(1, {2, 1, 1});
  EXPECT_NEAR(softmax_cross_entropy(z, t, &g), -0.5 * std::log(0.25) - 0.5 * std::log(0.75), 1e-6);
  EXPECT_NEAR(g.data()[0], 0.25 - 0.5, 1e-6);
  EXPECT_NEAR(g.data()[1], 0.75 - 0.5, 1e-6);
}

TEST(SoftmaxCrossEntropy, StableForHugeLogits) {
  Tensor z(1, {2, 1, 1});
  z.data()[0] = 1e4f;
  z.data()[1] = -1e4f;
  const float t[2] = {0.0f, 1.0f};
  EXPECT_NEAR(softmax_cross_entropy(z, t, nullptr), 2e4, 1.0);
}

TEST(SoftmaxCrossEntropy, GradientMatchesFiniteDifferences) {
  Tensor z = random_outputs(3, 6, 1);
  std::vector<float> t(18);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int s = 0; s < 3; ++s) {
    float sum = 0;
    for (int i = 0; i < 6; ++i) sum += (t[s * 6 + i] = u(rng));
    for (int i = 0; i < 6; ++i) t[s * 6 + i] /= sum;
  }
  const std::vector<float> w = {1.0f, 0.5f, 2.0f};
  check_loss_gradient(softmax_cross_entropy, z, t, nullptr, "cross-entropy");
  check_loss_gradient(softmax_cross_entropy, z, t, &w, "weighted cross-entropy");
}

TEST(MeanSquaredError, HandComputedValueAndGradient) {
  Tensor y(2, {1, 1, 1});
  y.data()[0] = 1.0f;
  y.data()[1] = -1.0f;
  const float t[2] = {0.0f, 1.0f};
  Tensor g(2, {1, 1, 1});
  EXPECT_NEAR(mean_squared_error(y, t, &g), (1.0 + 4.0) / 2, 1e-7);
  EXPECT_NEAR(g.data()[0], 2.0 * 1.0 / 2, 1e-7);
  EXPECT_NEAR(g.data()[1], 2.0 * -2.0 / 2, 1e-7);
  const std::vector<float> tv = {0.3f, -0.2f, 0.1f, 0.9f};
  check_loss_gradient(mean_squared_error, random_outputs(4, 1, 3), tv, nullptr, "mse");
}

TEST(GaussianNll, HandComputedValue) {
  // μ = 0, log σ² = 0, t = 1: ½(0 + 1) + ½ ln 2π.
  Tensor y(1, {2, 1, 1});
  y.data()[0] = 0.0f;
  y.data()[1] = 0.0f;
  const float t[1] = {1.0f};
  EXPECT_NEAR(gaussian_nll(y, t, nullptr), 0.5 + 0.5 * std::log(2 * std::numbers::pi), 1e-6);
}

TEST(GaussianNll, GradientMatchesFiniteDifferences) {
  const std::vector<float> t = {0.3f, -0.6f, 1.2f};
  const std::vector<float> w = {2.0f, 1.0f, 0.25f};
  check_loss_gradient(gaussian_nll, random_outputs(3, 2, 4), t, nullptr, "gaussian nll");
  check_loss_gradient(gaussian_nll, random_outputs(3, 2, 5), t, &w, "weighted gaussian nll");
}

TEST(GaussianNll, ClampsAWildLogVariance) {
  Tensor y(1, {2, 1, 1});
  y.data()[0] = 0.0f;
  y.data()[1] = -1e6f;
  const float t[1] = {1.0f};
  Tensor g(1, {2, 1, 1});
  EXPECT_TRUE(std::isfinite(gaussian_nll(y, t, &g)));
  EXPECT_EQ(g.data()[1], 0.0f);
  EXPECT_TRUE(std::isfinite(g.data()[0]));
}

// divide_by: the pieces of a batch, each divided by the whole batch's n, give the whole
// batch's gradient rows bit for bit and its loss as the sum of their shares (what the
// trainer's shards rely on).
TEST(Losses, PiecesDividedByTheBatchAddUpToTheBatch) {
  const int n = 7, k = 5;
  const Tensor z = random_outputs(n, k, 9);
  std::vector<float> t(n * k, 0.0f), w(n);
  for (int s = 0; s < n; ++s) {
    t[s * k + s % k] = 0.75f;
    t[s * k + (s + 1) % k] = 0.25f;
    w[s] = 0.5f + 0.25f * s;
  }
  Tensor whole_grad(n, z.shape());
  const double whole = softmax_cross_entropy(z, t.data(), &whole_grad, w.data());
  double pieces = 0;
  for (auto [first, count] : {std::pair{0, 3}, std::pair{3, 4}}) {
    Tensor part(count, z.shape()), grad(count, z.shape());
    std::copy(z.sample(first), z.sample(first) + count * k, part.data());
    pieces += softmax_cross_entropy(part, t.data() + first * k, &grad, w.data() + first, n);
    for (int i = 0; i < count * k; ++i) {
      ASSERT_EQ(grad.data()[i], whole_grad.sample(first)[i]) << first << " " << i;
    }
  }
  EXPECT_NEAR(pieces, whole, 1e-12 * whole);
}

}  // namespace
}  // namespace alvinn::nets
