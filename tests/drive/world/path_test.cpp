#include "drive/world/path.h"

#include <gtest/gtest.h>

#include <cmath>

namespace alvinn::drive {
namespace {

Path straight_x() { return Path({{0, 0}, {10, 0}, {20, 0}}, {}); }

TEST(Path, LeftOfDrivingDirectionIsPositive) {
  const Path p = straight_x();
  EXPECT_NEAR(p.project({5, 1.5}).lateral_m, 1.5, 1e-12);
  EXPECT_NEAR(p.project({5, -0.7}).lateral_m, -0.7, 1e-12);
  // The same points seen from a path driven the other way swap sides.
  const Path back({{20, 0}, {0, 0}}, {});
  EXPECT_NEAR(back.project({5, 1.5}).lateral_m, -1.5, 1e-12);
}

TEST(Path, ArcLengthAndPointsAlongIt) {
  const Path p({{0, 0}, {3, 4}, {3, 10}}, {3.0, 3.0, 4.0});
  EXPECT_NEAR(p.length_m(), 11.0, 1e-12);
  EXPECT_NEAR(p.point_at(8).x, 3.0, 1e-12);
  EXPECT_NEAR(p.point_at(8).y, 7.0, 1e-12);
  EXPECT_NEAR(p.heading_at(8), M_PI / 2, 1e-12);
  EXPECT_NEAR(p.project({4, 7}).s_m, 8.0, 1e-12);
  EXPECT_NEAR(p.point_at(100).y, 10.0, 1e-12);  // clamped
  EXPECT_NEAR(p.width_at(1.0), 3.0, 1e-12);
}

TEST(Path, DuplicatePointsAreDropped) {
  const Path p({{0, 0}, {0, 0}, {5, 0}, {5, 0}}, {});
  EXPECT_EQ(p.points().size(), 2u);
}

TEST(Path, ProjectNearStaysOnTheLapItWasOn) {
  // A square driven twice: the same point lies on both laps; the hint decides.
  std::vector<Vec2> pts;
  for (int lap = 0; lap < 2; ++lap) {
    for (Vec2 v : {Vec2{0, 0}, Vec2{100, 0}, Vec2{100, 100}, Vec2{0, 100}}) pts.push_back(v);
  }
  pts.push_back({0, 0});
  const Path p(pts, {});
  PathProjection hint = p.project({50, 0});
  EXPECT_NEAR(hint.s_m, 50, 1e-9);
  hint.segment = 4;  // second lap, first side
  hint.s_m = 400;
  EXPECT_NEAR(p.project_near({50, 0.5}, hint, 60).s_m, 450, 1e-9);
}

TEST(Path, CurvatureOfACircleIsOneOverRadius) {
  std::vector<Vec2> pts;
  const double r = 50;
  for (int i = 0; i <= 180; ++i)
    pts.push_back({r * std::cos(i * M_PI / 180), r * std::sin(i * M_PI / 180)});
  const Path p(pts, {});
  EXPECT_NEAR(p.max_curvature(30, 60), 1.0 / r, 0.002);
  EXPECT_NEAR(straight_x().max_curvature(0, 20), 0.0, 1e-12);
}

TEST(WrapAngle, IntoMinusPiPi) {
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * M_PI + 0.25), 0.25, 1e-12);
}

}  // namespace
}  // namespace alvinn::drive
