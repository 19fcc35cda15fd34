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

TEST(Expert, LookaheadShrinksBeforeATightCurve) {
  ExpertParams p;
  // A straight, then an 8 m radius arc from s = 100.
  std::vector<Vec2> pts;
  for (int i = 0; i <= 20; ++i) pts.push_back({i * 5.0, 0});
  for (int i = 1; i <= 25; ++i) {
    const double a = (M_PI / 2) * i / 25;
    pts.push_back({100 + 8 * std::sin(a), 8 - 8 * std::cos(a)});
  }
  const Path path(pts, {});
  const CurvatureProfile c(path);
  EXPECT_NEAR(adaptive_lookahead_m(p, 5, c, 20), lookahead_m(p, 5), 1e-12);  // straight
  EXPECT_NEAR(adaptive_lookahead_m(p, 5, c, 100), 0.5 * 8, 0.3);            // in the arc
  EXPECT_GE(adaptive_lookahead_m(p, 5, c, 100), p.lookahead_floor_m);
}

// Closed loop without SUMO: an 8 m radius right angle at the curve speed for 2.5 m/s^2
// (4.5 m/s) is tracked within 0.5 m by the centre of the car, entering from a straight.
TEST(Expert, TracksAnEightMetreRadiusTurnWithinHalfAMetre) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= 30; ++i) pts.push_back({i * 2.0, 0});
  const double r = 8;
  for (int i = 1; i <= 30; ++i) {
    const double a = (M_PI / 2) * i / 30;
    pts.push_back({60 + r * std::sin(a), r - r * std::cos(a)});
  }
  for (int i = 1; i <= 30; ++i) pts.push_back({60 + r, r + 2.0 * i});
  const Path path(pts, {});
  VehicleParams vp;
  Expert expert;
  VehicleState2D car;
  car.pose = {0, 0, 0, std::sqrt(2.5 * r)};
  PathProjection proj = path.project({car.pose.x, car.pose.y});
  double max_err = 0;
  Observation obs;
  for (int i = 0; i < 400 && proj.s_m < path.length_m() - 20; ++i) {
    proj = path.project_near({car.pose.x, car.pose.y}, proj, 30);
    const Vec2 c = vehicle_centre(vp, car.pose);
    const PathProjection cp = path.project_near(c, proj, 30);
    max_err = std::max(max_err, std::abs(cp.lateral_m));
    PolicyContext ctx{nullptr, &car.pose, &path, &proj, 0.1, static_cast<std::uint64_t>(i)};
    step_bicycle(vp, expert.act(obs, ctx).curvature_per_m, 0, 0.1, car);
  }
  EXPECT_GT(proj.s_m, 60 + r * M_PI / 2 + 20);  // through the turn
  EXPECT_LT(max_err, 0.5);
}

}  // namespace
}  // namespace alvinn::drive
