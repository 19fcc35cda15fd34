#include "nets/acting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace alvinn::nets {
namespace {

TEST(Acting, DecodeOfEachHead) {
  BinLayout l;
  std::vector<float> logits(l.count, 0.0f);
  logits[20] = 10.0f;
  EXPECT_NEAR(decode_curvature(HeadKind::kBins, l, logits), l.centre_per_m(20),
              0.01f * l.spacing_per_m());
  const float reg[1] = {0.5f};
  EXPECT_FLOAT_EQ(decode_curvature(HeadKind::kRegression, l, reg), 0.5f * l.kappa_max_per_m);
  const float gauss[2] = {-2.0f, 0.0f};
  EXPECT_FLOAT_EQ(decode_curvature(HeadKind::kGaussian, l, gauss), -l.kappa_max_per_m);
}

TEST(Acting, BinSamplesFollowTheSoftmax) {
  // Histogram of 40,000 draws vs. the softmax probabilities: every bin within 4 standard
  // errors (seeded, so this is a fixed check, not a flaky one).
  BinLayout l;
  l.count = 5;
  const std::vector<float> logits = {0.0f, 1.0f, 2.0f, 0.5f, -1.0f};
  std::vector<float> p(5);
  softmax(logits, p);
  SteeringSampler sampler(123);
  const int draws = 40000;
  std::vector<int> hist(5, 0);
  for (int i = 0; i < draws; ++i) ++hist[sampler.sample_bin(logits)];
  for (int i = 0; i < 5; ++i) {
    const double se = std::sqrt(p[i] * (1 - p[i]) / draws);
    EXPECT_NEAR(static_cast<double>(hist[i]) / draws, p[i], 4 * se) << "bin " << i;
  }
}

TEST(Acting, GaussianSamplesHaveThePredictedMoments) {
  BinLayout l;
  const float out[2] = {0.2f, std::log(0.3f * 0.3f)};  // μ = 0.2 κmax, σ = 0.3 κmax
  SteeringSampler sampler(9);
  const int draws = 40000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < draws; ++i) {
    const double k = sampler.sample(HeadKind::kGaussian, l, out) / l.kappa_max_per_m;
    sum += k;
    sum2 += k * k;
  }
  const double mean = sum / draws, sd = std::sqrt(sum2 / draws - mean * mean);
  EXPECT_NEAR(mean, 0.2, 4 * 0.3 / std::sqrt(draws));
  EXPECT_NEAR(sd, 0.3, 0.01);  // clamping at ±1 is ≥ 2.6σ away: negligible
}

TEST(Acting, SameSeedSameDraws) {
  BinLayout l;
  std::vector<float> logits(l.count);
  for (int i = 0; i < l.count; ++i) logits[i] = std::sin(0.3f * i);
  SteeringSampler a(5), b(5), c(6);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const float x = a.sample(HeadKind::kBins, l, logits);
    EXPECT_EQ(x, b.sample(HeadKind::kBins, l, logits));
    differs |= x != c.sample(HeadKind::kBins, l, logits);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace alvinn::nets
