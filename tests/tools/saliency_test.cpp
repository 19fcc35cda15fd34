// Saliency maps of driving networks (tools/saliency/saliency.h): a model that only sees a known
// region of the frame must put its heat there, by both methods; deterministic; bad input.
#include "tools/saliency/saliency.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "common/error.h"
#include "nets/model.h"

namespace alvinn::tools {
namespace {

constexpr int kRows = 30, kCols = 32;
// The only pixels the test model looks at: rows [10, 18), columns [4, 12).
constexpr int kTop = 10, kBottom = 18, kLeft = 4, kRight = 12;

// Heat below this (of the frame's peak) counts as none.
constexpr double kZero = 1e-4;

bool in_region(int r, int c) { return r >= kTop && r < kBottom && c >= kLeft && c < kRight; }

// ALVINN's MLP with random weights, then every first-layer weight outside the region set
// to 0: pixels outside the region cannot change the output at all.
nets::Model region_model() {
  nets::Model m = nets::make_model("mlp", nets::HeadKind::kBins, {}, {}, 7, "test");
  // Layer 0 is fc 960 -> 5: W (5 x 960, row-major) first in the parameter vector.
  std::span<float> w = m.net.params();
  for (int o = 0; o < 5; ++o)
    for (int r = 0; r < kRows; ++r)
      for (int c = 0; c < kCols; ++c)
        if (!in_region(r, c)) w[size_t(o) * kRows * kCols + size_t(r) * kCols + c] = 0.0f;
  // Large weights inside, so that the sigmoid layer is far from flat.
  for (float& v : w.subspan(0, size_t(5) * kRows * kCols)) v *= 4.0f;
  return m;
}

std::vector<uint8_t> random_frame(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> px(0, 255);
  std::vector<uint8_t> f(size_t(kRows) * kCols);
  for (auto& p : f) p = uint8_t(px(rng));
  return f;
}

struct RegionStats {
  double inside_mean = 0, outside_mean = 0, far_max = 0;
  int inside_positive = 0;
};

// `reach` [px]: pixels farther than this from the region must have no heat.
RegionStats region_stats(const std::vector<float>& heat, int reach) {
  RegionStats s;
  int inside = 0, outside = 0;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) {
      const float h = heat[size_t(r) * kCols + c];
      if (in_region(r, c)) {
        s.inside_mean += h;
        ++inside;
        if (h > kZero) ++s.inside_positive;
      } else {
        s.outside_mean += h;
        ++outside;
      }
      const bool far =
          r < kTop - reach || r >= kBottom + reach || c < kLeft - reach || c >= kRight + reach;
      if (far) s.far_max = std::max(s.far_max, double(h));
    }
  s.inside_mean /= inside;
  s.outside_mean /= outside;
  return s;
}

TEST(Saliency, OcclusionHeatLiesWhereTheModelLooks) {
  SaliencyOptions o;  // occlusion, 6x6 patches every 2 px
  Saliency sal(region_model(), "region.alv", o);
  const auto frame = random_frame(1);
  std::vector<float> heat;
  sal.compute(frame.data(), kRows, kCols, 1, heat);
  ASSERT_EQ(heat.size(), size_t(kRows) * kCols);
  EXPECT_GT(sal.last_peak(), 0.0f);
  EXPECT_EQ(*std::max_element(heat.begin(), heat.end()), 1.0f);  // normalised to the peak
  const RegionStats s = region_stats(heat, o.patch - 1);
  // A patch that misses the region changes nothing: no heat beyond a patch's reach (up to
  // rounding: batched and single forward passes may sum in another order).
  EXPECT_LT(s.far_max, kZero);
  EXPECT_EQ(s.inside_positive, (kBottom - kTop) * (kRight - kLeft));
  EXPECT_GT(s.inside_mean, 3 * s.outside_mean);
}

TEST(Saliency, GradientHeatIsExactlyZeroOutsideTheRegion) {
  SaliencyOptions o;
  o.method = SaliencyMethod::kGradient;
  Saliency sal(region_model(), "region.alv", o);
  const auto frame = random_frame(2);
  std::vector<float> heat;
  sal.compute(frame.data(), kRows, kCols, 1, heat);
  const RegionStats s = region_stats(heat, 0);
  EXPECT_LT(s.far_max, kZero);
  EXPECT_GT(s.inside_mean, 100 * kZero);
  EXPECT_GE(s.inside_positive, (kBottom - kTop) * (kRight - kLeft) * 9 / 10);
  EXPECT_EQ(*std::max_element(heat.begin(), heat.end()), 1.0f);
}

TEST(Saliency, SameModelAndFrameGiveTheSameHeatBitForBit) {
  for (const SaliencyMethod m : {SaliencyMethod::kOcclusion, SaliencyMethod::kGradient}) {
    SaliencyOptions o;
    o.method = m;
    Saliency a(region_model(), "a", o), b(region_model(), "b", o);
    const auto frame = random_frame(3);
    std::vector<float> h1, h2, h3;
    a.compute(frame.data(), kRows, kCols, 1, h1);
    a.compute(frame.data(), kRows, kCols, 1, h2);
    b.compute(frame.data(), kRows, kCols, 1, h3);
    EXPECT_EQ(h1, h2);
    EXPECT_EQ(h1, h3);
    // And another frame gives another map: the heat follows the input.
    const auto other = random_frame(4);
    a.compute(other.data(), kRows, kCols, 1, h2);
    EXPECT_NE(h1, h2);
  }
}

TEST(Saliency, WorksForTheCnnAndColourInput) {
  nets::InputSpec in;
  in.channels = 3;
  SaliencyOptions o;
  o.batch = 7;  // odd: rounded down to whole (+, -) pairs for the gradient
  for (const SaliencyMethod method : {SaliencyMethod::kOcclusion, SaliencyMethod::kGradient}) {
    o.method = method;
    Saliency sal(nets::make_model("cnn:C=3", nets::HeadKind::kBins, {}, in, 5, "t"), "cnn", o);
    std::vector<uint8_t> frame(size_t(kRows) * kCols * 3);
    std::mt19937 rng(9);
    for (auto& p : frame) p = uint8_t(rng() % 256);
    std::vector<float> heat;
    sal.compute(frame.data(), kRows, kCols, 3, heat);
    EXPECT_EQ(heat.size(), size_t(kRows) * kCols);
    for (float h : heat) {
      EXPECT_GE(h, 0.0f);
      EXPECT_LE(h, 1.0f);
    }
    EXPECT_GT(sal.last_peak(), 0.0f);
  }
}

TEST(Saliency, RegressionHeadScoresTheCurvatureChange) {
  nets::Model m = nets::make_model("mlp:N=1", nets::HeadKind::kRegression, {}, {}, 3, "test");
  Saliency sal(std::move(m), "reg", {});
  const auto frame = random_frame(5);
  std::vector<float> heat;
  sal.compute(frame.data(), kRows, kCols, 1, heat);
  EXPECT_GT(sal.last_peak(), 0.0f);
  EXPECT_LE(sal.last_peak(), 1.0f);
}

TEST(Saliency, FrameOfAnotherSizeIsAnErrorNamingTheModel) {
  Saliency sal(region_model(), "models/region.alv", {});
  std::vector<uint8_t> frame(size_t(20) * 20);
  std::vector<float> heat;
  try {
    sal.compute(frame.data(), 20, 20, 1, heat);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("models/region.alv: saliency: the frames are 20x20x1"),
              std::string::npos)
        << e.what();
  }
}

TEST(Saliency, BadOptionsAndMethodNamesAreErrors) {
  SaliencyOptions o;
  o.patch = 40;
  o.stride = 0;
  try {
    Saliency(region_model(), "m.alv", o);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("patch"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stride"), std::string::npos) << msg;  // all problems at once
  }
  EXPECT_EQ(parse_saliency_method("gradient", "x"), SaliencyMethod::kGradient);
  EXPECT_THROW(parse_saliency_method("lime", "--saliency-method"), Error);
  EXPECT_THROW(Saliency(std::filesystem::path("/no/such/model.alv")), Error);
}

}  // namespace
}  // namespace alvinn::tools
