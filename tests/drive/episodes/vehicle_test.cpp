#include "drive/episodes/vehicle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace alvinn::drive {
namespace {

TEST(Bicycle, PositiveCurvatureTurnsLeft) {
  VehicleParams p;
  VehicleState2D s;
  s.pose = {0, 0, 0, 10};
  s.curvature_per_m = 0.05;
  for (int i = 0; i < 10; ++i) step_bicycle(p, 0.05, 0, 0.1, s);
  EXPECT_GT(s.pose.heading_rad, 0.0);
  EXPECT_GT(s.pose.y, 0.0);
}

TEST(Bicycle, ConstantCurvatureDrivesACircleOfRadiusOneOverKappa) {
  VehicleParams p;
  VehicleState2D s;
  s.pose = {0, 0, 0, 10};
  s.curvature_per_m = 0.02;  // already steering: no rate limit transient
  for (int i = 0; i < 500; ++i) {
    step_bicycle(p, 0.02, 0, 0.1, s);
    // Circle centre at (0, 50).
    EXPECT_NEAR(std::hypot(s.pose.x, s.pose.y - 50), 50, 1e-9);
  }
}

TEST(Bicycle, CurvatureAndItsRateAreLimited) {
  VehicleParams p;
  VehicleState2D s;
  s.pose = {0, 0, 0, 5};
  step_bicycle(p, 10.0, 0, 0.1, s);
  EXPECT_NEAR(s.curvature_per_m, p.max_curvature_rate * 0.1, 1e-12);
  for (int i = 0; i < 100; ++i) step_bicycle(p, 10.0, 0, 0.1, s);
  EXPECT_NEAR(s.curvature_per_m, p.max_curvature_per_m, 1e-12);
  step_bicycle(p, -10.0, 0, 0.1, s);
  EXPECT_NEAR(s.curvature_per_m, p.max_curvature_per_m - p.max_curvature_rate * 0.1, 1e-12);
}

TEST(Bicycle, SpeedNeverGoesBelowZero) {
  VehicleParams p;
  VehicleState2D s;
  s.pose = {0, 0, 0, 0.3};
  step_bicycle(p, 0, -100, 0.1, s);
  EXPECT_EQ(s.pose.speed_mps, 0.0);
  EXPECT_GE(s.pose.x, 0.0);
}

TEST(Idm, FreeRoadAcceleratesTowardsTargetAndNotBeyond) {
  VehicleParams p;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(idm_accel(p, 0, 10, inf, 0), p.max_accel_mps2, 1e-12);
  EXPECT_NEAR(idm_accel(p, 10, 10, inf, 0), 0, 1e-12);
  EXPECT_LT(idm_accel(p, 12, 10, inf, 0), 0);
}

TEST(Idm, StopsBehindAStandingLeaderWithoutTouchingIt) {
  VehicleParams p;
  double x = 0, v = 15;
  const double leader_rear = 150;
  for (int i = 0; i < 600; ++i) {
    const double a = idm_accel(p, v, 15, leader_rear - x, 0);
    v = std::max(0.0, v + a * 0.1);
    x += v * 0.1;
    ASSERT_LT(x, leader_rear);
  }
  EXPECT_LT(v, 0.05);
  EXPECT_GT(leader_rear - x, 0.5 * p.min_gap_m);
}

TEST(Vehicle, CentreAndFrontAlongTheHeading) {
  VehicleParams p;
  const EgoPose e{1, 2, M_PI / 2, 0};
  EXPECT_NEAR(vehicle_centre(p, e).y, 2 + p.centre_offset_m(), 1e-12);
  EXPECT_NEAR(vehicle_front(p, e).y, 2 + p.front_offset_m(), 1e-12);
  EXPECT_NEAR(vehicle_front(p, e).x, 1, 1e-12);
}

}  // namespace
}  // namespace alvinn::drive
