#include "nets/synthetic_road.h"

#include <gtest/gtest.h>

#include <vector>

namespace alvinn::nets {
namespace {

// Column of the brightest pixel mass in a row (the road centre).
double road_centre(const std::uint8_t* frame, int row, int width) {
  double sum = 0, moment = 0;
  for (int x = 0; x < width; ++x) {
    const double v = std::max(0, frame[row * width + x] - 110);
    sum += v;
    moment += v * x;
  }
  return moment / sum;
}

TEST(SyntheticRoad, PositiveCurvatureLeansLeftAtTheTop) {
  SyntheticRoadConfig c;
  c.noise = 0;
  std::vector<std::uint8_t> f(30 * 32);
  std::uint64_t rng = 1;
  render_synthetic_road(c, c.kappa_max_per_m, 0.0f, rng, f.data());
  EXPECT_NEAR(road_centre(f.data(), 29, 32), 15.5, 0.6);
  EXPECT_NEAR(road_centre(f.data(), 0, 32), 15.5 - c.bend_px, 1.0);
  render_synthetic_road(c, -c.kappa_max_per_m, 0.0f, rng, f.data());
  EXPECT_NEAR(road_centre(f.data(), 0, 32), 15.5 + c.bend_px, 1.0);
}

TEST(SyntheticRoad, SameSeedSameSet) {
  SyntheticRoadConfig c;
  const auto a = make_synthetic_road(c, 50, 3), b = make_synthetic_road(c, 50, 3);
  ASSERT_EQ(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.curvature_per_m(i), b.curvature_per_m(i));
    EXPECT_TRUE(std::equal(a.frame(i), a.frame(i) + 960, b.frame(i)));
    EXPECT_LE(std::abs(a.curvature_per_m(i)), c.kappa_max_per_m);
  }
}

}  // namespace
}  // namespace alvinn::nets
