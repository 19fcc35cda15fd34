#include "drive/drivers/expert.h"

#include <gtest/gtest.h>

#include <cmath>

#include "drive/episodes/vehicle.h"

namespace alvinn::drive {
namespace {

TEST(PurePursuit, TargetToTheLeftGivesPositiveCurvature) {
  const EgoPose e{0, 0, 0, 10};
  EXPECT_GT(pure_pursuit_curvature(e, {10, 1}), 0);
  EXPECT_LT(pure_pursuit_curvature(e, {10, -1}), 0);
  EXPECT_NEAR(pure_pursuit_curvature(e, {10, 0}), 0, 1e-12);
  // The arc through the target: radius = d^2 / (2 y).
  EXPECT_NEAR(pure_pursuit_curvature(e, {0, 10}), 2.0 / 10.0, 1e-12);
}

TEST(Expert, LookaheadGrowsWithSpeedWithinLimits) {
  ExpertParams p;
  EXPECT_NEAR(lookahead_m(p, 0), p.lookahead_min_m, 1e-12);
  EXPECT_GT(lookahead_m(p, 10), lookahead_m(p, 5));
  EXPECT_NEAR(lookahead_m(p, 1000), p.lookahead_max_m, 1e-12);
}

// Closed loop without SUMO: the expert steers the bicycle along an S-bend (left then right
// curves of 60 m radius) and stays within a few centimetres of the centre line.
TEST(Expert, TracksCurvesInBothDirections) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= 50; ++i) pts.push_back({i * 2.0, 0});
  const double r = 60;
  const Vec2 c1{100, r};
  for (int i = 1; i <= 90; ++i) {
    const double a = -M_PI / 2 + i * M_PI / 180;
    pts.push_back({c1.x + r * std::cos(a), c1.y + r * std::sin(a)});
  }
  const Vec2 c2{100 + 2 * r, r};  // continue turning right around the next centre
  for (int i = 1; i <= 90; ++i) {
    const double a = M_PI - i * M_PI / 180;
    pts.push_back({c2.x + r * std::cos(a), c2.y + r * std::sin(a)});
  }
  const Path path(pts, {});
  VehicleParams vp;
  Expert expert;
  VehicleState2D car;
  car.pose = {0, 0.5, 0, 10};  // start half a metre left of the centre
  PathProjection proj = path.project({car.pose.x, car.pose.y});
  double max_err = 0;
  Observation obs;
  for (int i = 0; i < 400 && proj.s_m < path.length_m() - 30; ++i) {
    proj = path.project_near({car.pose.x, car.pose.y}, proj, 30);
    if (i > 50) max_err = std::max(max_err, std::abs(proj.lateral_m));
    PolicyContext ctx{nullptr, &car.pose, &path, &proj, 0.1, static_cast<std::uint64_t>(i)};
    const Action a = expert.act(obs, ctx);
    EXPECT_EQ(a.who, Driver::kExpert);
    step_bicycle(vp, a.curvature_per_m, 0, 0.1, car);
  }
  EXPECT_GT(proj.s_m, 250);  // got through both curves
  EXPECT_LT(max_err, 0.5);   // the worst is where the curvature reverses
}

}  // namespace
}  // namespace alvinn::drive
