#include "nets/bins.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>
#include <vector>

namespace alvinn::nets {
namespace {

// Round-trip error [bins, the local bin width] of encode → decode, max and mean over 2001
// curvatures covering the whole range (ends included).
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
    const double err = std::abs(decode_bins(l, hump, method) - k) / l.width_at_per_m(k);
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

// Round-trip error [1/m] of encode → decode by |κ| band, over 4001 curvatures of ±0.125 1/m
// (a junction turn's 8 m radius): what a layout loses to sub-bin decoding and to clamping.
struct BandErrors {
  static constexpr int kBands = 5;
  static constexpr float kEdges[kBands + 1] = {0.0f, 0.01f, 0.03f, 0.06f, 0.1f, 0.1251f};
  double max_per_m[kBands] = {}, mean_per_m[kBands] = {};
};

BandErrors band_errors(const BinLayout& l, BinDecode method) {
  std::vector<float> hump(l.count);
  BandErrors r;
  int n[BandErrors::kBands] = {};
  const int steps = 4000;
  for (int i = 0; i <= steps; ++i) {
    const float k = -0.125f + 0.25f * i / steps;
    encode_bins(l, k, hump);
    const double err = std::abs(decode_bins(l, hump, method) - k);
    int b = 0;
    while (b + 1 < BandErrors::kBands && std::abs(k) >= BandErrors::kEdges[b + 1]) ++b;
    r.max_per_m[b] = std::max(r.max_per_m[b], err);
    r.mean_per_m[b] += err;
    ++n[b];
  }
  for (int b = 0; b < BandErrors::kBands; ++b) r.mean_per_m[b] /= std::max(1, n[b]);
  return r;
}

TEST(Bins, WarpedLayoutIsMonotoneAndInvertible) {
  const BinLayout l = junction_bin_layout();
  ASSERT_TRUE(l.valid());
  EXPECT_FLOAT_EQ(l.centre_per_m(0), -l.kappa_max_per_m);
  EXPECT_FLOAT_EQ(l.centre_per_m(l.count - 1), l.kappa_max_per_m);
  EXPECT_NEAR(l.position(0.0f), 0.5 * (l.count - 1), 1e-5);
  for (int i = 1; i < l.count; ++i) {
    EXPECT_GT(l.centre_per_m(i), l.centre_per_m(i - 1));
    EXPECT_NEAR(l.centre_per_m(i) + l.centre_per_m(l.count - 1 - i), 0.0, 1e-7);  // odd
    EXPECT_NEAR(l.position(l.centre_per_m(i)), i, 1e-4);
    EXPECT_EQ(l.nearest_bin(l.centre_per_m(i)), i);
  }
  // Bins grow away from straight ahead, and the local width is dκ/dp.
  for (float k : {0.0f, 0.01f, 0.05f, 0.1f}) {
    const float p = l.position(k);
    const double numeric = (l.curvature_at(p + 1e-2f) - l.curvature_at(p - 1e-2f)) / 2e-2;
    EXPECT_NEAR(l.width_at_per_m(k), numeric, 1e-3 * numeric) << k;
    EXPECT_LT(l.width_at_per_m(k), l.width_at_per_m(k + 0.01f));
  }
  EXPECT_EQ(l.nearest_bin(1.0f), l.count - 1);
  EXPECT_EQ(l.nearest_bin(-1.0f), 0);
}

TEST(Bins, JunctionLayoutCoversTurnsAndKeepsTheStraightResolution) {
  const BinLayout old_layout, junction = junction_bin_layout();
  BinLayout uniform_wide;  // the plain alternative: the default's 30 bins stretched to 0.125
  uniform_wide.kappa_max_per_m = 0.125f;
  // Finer than today near straight ahead, and the range reaches an 8 m radius.
  EXPECT_LE(junction.spacing_per_m(), old_layout.spacing_per_m());
  EXPECT_GE(junction.kappa_max_per_m, 0.125f);
  EXPECT_STREQ(bin_layout_name(junction), "junction");
  EXPECT_STREQ(bin_layout_name(old_layout), "default");
  EXPECT_EQ(bin_layout_named("junction"), junction);
  EXPECT_FALSE(bin_layout_named("nope").has_value());

  // Measured report (this test's output; 2026-12-22): bin widths, then round-trip errors by
  // |κ| band. Gaussian fit, max [1/m]: default layout < 1e-5 inside ±0.03 and the clamp
  // beyond (0.095 at 0.125); junction layout < 1e-4 everywhere (≤ 0.01 local bins).
  std::printf("bin width [1/m per bin] at |kappa| = 0 / 0.01 / 0.017 / 0.03 / 0.05 / 0.125:\n");
  const std::pair<const char*, BinLayout> layouts[] = {
      {"default (30, 0.03, uniform)", old_layout},
      {"uniform 30 to 0.125", uniform_wide},
      {"junction (40, 0.125, knee 0.0125)", junction}};
  for (const auto& [name, l] : layouts) {
    std::printf("  %-34s", name);
    for (float k : {0.0f, 0.01f, 0.017f, 0.03f, 0.05f, 0.125f}) {
      std::printf(" %.5f", std::abs(k) <= l.kappa_max_per_m ? l.width_at_per_m(k) : NAN);
    }
    std::printf("\n");
  }
  std::printf("round trip |decoded - kappa| [1/m], max (mean) by |kappa| band:\n");
  std::printf("  %-34s %-9s", "layout", "decoder");
  for (int b = 0; b < BandErrors::kBands; ++b) {
    std::printf("   [%.2f,%.3f)      ", BandErrors::kEdges[b], BandErrors::kEdges[b + 1]);
  }
  std::printf("\n");
  for (const auto& [name, l] : layouts) {
    for (const auto& [dname, d] :
         {std::pair{"argmax", BinDecode::kArgmax}, std::pair{"centre", BinDecode::kCentreOfMass},
          std::pair{"fit", BinDecode::kGaussianFit}}) {
      const BandErrors e = band_errors(l, d);
      std::printf("  %-34s %-9s", name, dname);
      for (int b = 0; b < BandErrors::kBands; ++b) {
        std::printf(" %.2e (%.2e)", e.max_per_m[b], e.mean_per_m[b]);
      }
      std::printf("\n");
    }
  }
  const BandErrors old_fit = band_errors(old_layout, BinDecode::kGaussianFit);
  const BandErrors new_fit = band_errors(junction, BinDecode::kGaussianFit);
  // Inside ±0.03 both decode finely; the old layout clamps junction turns.
  EXPECT_LT(old_fit.max_per_m[0], 1e-5);
  EXPECT_LT(new_fit.max_per_m[0], 1e-5);
  EXPECT_GT(old_fit.max_per_m[4], 0.09);
  for (int b = 0; b < BandErrors::kBands; ++b) EXPECT_LT(new_fit.max_per_m[b], 1e-4) << b;
  // In local bins, the warped layout's fit is as exact as the uniform one's.
  const RoundTrip rt = round_trip(junction, BinDecode::kGaussianFit);
  EXPECT_LT(rt.max_bins, 0.01);
}

// The turns layout reaches the car's turning limit (the planned path turns down to 7 m,
// 0.143 1/m, beyond the junction layout's 0.125) and keeps the junction layout's resolution
// inside ±0.125; decoding stays as exact over the whole ±0.2.
TEST(Bins, TurnsLayoutReachesTheCarsLimitAndKeepsTheJunctionResolution) {
  const BinLayout turns = turns_bin_layout(), junction = junction_bin_layout(), old_layout;
  ASSERT_TRUE(turns.valid());
  EXPECT_STREQ(bin_layout_name(turns), "turns");
  EXPECT_EQ(bin_layout_named("turns"), turns);
  EXPECT_NE(turns, junction);
  EXPECT_GE(turns.kappa_max_per_m, 0.2f);  // VehicleParams::max_curvature_per_m
  EXPECT_LE(turns.spacing_per_m(), old_layout.spacing_per_m());
  for (float k : {0.0f, 0.01f, 0.017f, 0.03f, 0.05f, 0.1f, 0.125f}) {
    EXPECT_NEAR(turns.width_at_per_m(k), junction.width_at_per_m(k),
                0.003 * junction.width_at_per_m(k))
        << k;
  }
  // A 7 m turn's label is inside the range (not clamped), and the decoded curvature is the
  // label, where the junction layout decodes it at its edge.
  std::vector<float> hump(turns.count), hump_j(junction.count);
  for (float k : {0.143f, 0.15f, 0.18f, -0.15f}) {
    encode_bins(turns, k, hump);
    EXPECT_NEAR(decode_bins(turns, hump, BinDecode::kGaussianFit), k, 1e-4) << k;
    encode_bins(junction, k, hump_j);
    EXPECT_GT(std::abs(decode_bins(junction, hump_j, BinDecode::kGaussianFit) - k), 0.015) << k;
  }
  double worst = 0;
  for (int i = 0; i <= 4000; ++i) {
    const float k = -0.2f + 0.4f * i / 4000;
    encode_bins(turns, k, hump);
    worst = std::max(worst, double(std::abs(decode_bins(turns, hump, BinDecode::kGaussianFit) - k)));
  }
  std::printf("turns layout: width at 0 %.5f, at 0.125 %.5f, at 0.2 %.5f [1/m per bin]; "
              "round trip max %.2e 1/m over +-0.2\n",
              turns.width_at_per_m(0), turns.width_at_per_m(0.125f), turns.width_at_per_m(0.2f),
              worst);
  EXPECT_LT(worst, 1e-4);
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
