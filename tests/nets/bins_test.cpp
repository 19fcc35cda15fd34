#include "nets/bins.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

namespace alvinn::nets {
namespace {

// Round-trip error [bins] of encode → decode, max and mean over 2001 curvatures covering
// the whole range (ends included).
struct RoundTrip {
  double max_bins = 0, mean_bins = 0;
};

RoundTrip round_trip(const BinLayout& l, BinDecode method) {
  std::vector<float> hump(l.count);
  RoundTrip r;
  const int steps = 2000;
  for (int i = 0; i <= steps; ++i) {
    const float k = -l.kappa_max_per_m + 2.0f * l.kappa_max_per_m * i / steps;
    encode_bins(l, k, hump);
    const double err = std::abs(decode_bins(l, hump, method) - k) / l.spacing_per_m();
    r.max_bins = std::max(r.max_bins, err);
    r.mean_bins += err / (steps + 1);
  }
  return r;
}

TEST(Bins, EncodeIsANormalisedHumpAtTheCurvature) {
  BinLayout l;
  std::vector<float> hump(l.count);
  encode_bins(l, l.centre_per_m(12), hump);
  EXPECT_NEAR(std::accumulate(hump.begin(), hump.end(), 0.0), 1.0, 1e-6);
  EXPECT_EQ(std::max_element(hump.begin(), hump.end()) - hump.begin(), 12);
  // ALVINN's exp(−d²/10): the neighbour is exp(−0.1) of the peak.
  EXPECT_NEAR(hump[13] / hump[12], std::exp(-0.1), 1e-5);
  EXPECT_NEAR(hump[11] / hump[12], std::exp(-0.1), 1e-5);
}

TEST(Bins, CurvatureOutsideTheRangeClamps) {
  BinLayout l;
  std::vector<float> a(l.count), b(l.count);
  encode_bins(l, 10.0f, a);
  encode_bins(l, l.kappa_max_per_m, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(l.nearest_bin(-1.0f), 0);
  EXPECT_EQ(l.nearest_bin(1.0f), l.count - 1);
  EXPECT_EQ(l.nearest_bin(0.0f), 15);  // 30 bins: 0 is between 14 and 15, rounds up
}

TEST(Bins, RoundTripAccuracyOverTheWholeRange) {
  // Measured (30 bins, σ = √5): argmax max 0.50 bins; centre of mass (symmetric window)
  // max ≈ 0.5 near the ends, where the window shrinks; Gaussian fit max < 0.001 bins.
  // The Gaussian fit is the default decoder (kDefaultBinDecode).
  for (float sigma : {1.0f, 2.2360680f, 3.0f}) {
    BinLayout l;
    l.sigma_bins = sigma;
    const RoundTrip am = round_trip(l, BinDecode::kArgmax);
    const RoundTrip com = round_trip(l, BinDecode::kCentreOfMass);
    const RoundTrip fit = round_trip(l, BinDecode::kGaussianFit);
    std::printf(
        "sigma %.3f  argmax max %.4f mean %.4f | centre of mass max %.4f mean %.4f | "
        "gaussian fit max %.6f mean %.6f [bins]\n",
        sigma, am.max_bins, am.mean_bins, com.max_bins, com.mean_bins, fit.max_bins, fit.mean_bins);
    EXPECT_LE(am.max_bins, 0.5001);
    EXPECT_LT(com.mean_bins, am.mean_bins);
    EXPECT_LT(fit.max_bins, 0.01);
    EXPECT_LE(fit.max_bins, com.max_bins);
  }
  EXPECT_EQ(kDefaultBinDecode, BinDecode::kGaussianFit);
}

TEST(Bins, GaussianFitFallsBackOnAFlatOutput) {
  BinLayout l;
  std::vector<float> flat(l.count, 1.0f / l.count);
  const float k = decode_bins(l, flat, BinDecode::kGaussianFit);
  EXPECT_TRUE(std::isfinite(k));
  EXPECT_LE(std::abs(k), l.kappa_max_per_m);
}

TEST(Bins, SoftmaxIsStableForHugeLogits) {
  std::vector<float> z = {1000.0f, 999.0f, -1000.0f}, p(3);
  softmax(z, p);
  EXPECT_NEAR(p[0], 1.0 / (1.0 + std::exp(-1.0)), 1e-6);
  EXPECT_NEAR(p[2], 0.0, 1e-30);
}

}  // namespace
}  // namespace alvinn::nets
