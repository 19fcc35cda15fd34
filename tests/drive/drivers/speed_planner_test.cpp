// The speed planner's maths and its decisions, without SUMO: braking envelopes, curve
// speeds, a closed loop before a tight curve, and junction links from a scripted oracle.
#include "drive/drivers/speed_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "drive/drivers/curvature_profile.h"
#include "drive/episodes/vehicle.h"
#include "drive/world/route_lanes.h"
#include "drive/world/route_planner.h"
#include "drive/world/scenario.h"
#include "common/error.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

constexpr double kTol = 1e-9;

// A straight of `straight_m` along +x, then a left arc of radius r through `angle_rad`,
// then 60 m straight on; vertices every ~0.5 m on the arc.
Path straight_then_arc(double straight_m, double r, double angle_rad) {
  std::vector<Vec2> pts;
  for (double x = 0; x <= straight_m + 1e-9; x += 5) pts.push_back({x, 0});
  const int n = static_cast<int>(std::ceil(r * angle_rad / 0.5));
  for (int i = 1; i <= n; ++i) {
    const double a = angle_rad * i / n;
    pts.push_back({straight_m + r * std::sin(a), r - r * std::cos(a)});
  }
  const Vec2 e = pts.back();
  for (int i = 1; i <= 12; ++i) {
    pts.push_back({e.x + 5.0 * i * std::cos(angle_rad), e.y + 5.0 * i * std::sin(angle_rad)});
  }
  return Path(pts, {});
}

TEST(SpeedPlannerMaths, CurveSpeedIsTheLateralAccelerationLimit) {
  EXPECT_NEAR(curve_speed_mps(1.0 / 8, 2.5), std::sqrt(20.0), kTol);
  EXPECT_NEAR(curve_speed_mps(-1.0 / 8, 2.5), std::sqrt(20.0), kTol);  // either direction
  EXPECT_TRUE(std::isinf(curve_speed_mps(0, 2.5)));
}

TEST(SpeedPlannerMaths, BrakingEnvelopeIsConstantDeceleration) {
  // v^2 = limit^2 + 2 b d: 10 m/s stops within 25 m at 2 m/s^2.
  EXPECT_NEAR(braking_envelope_mps(0, 25, 2), 10, kTol);
  EXPECT_NEAR(braking_envelope_mps(5, 0, 2), 5, kTol);
  EXPECT_NEAR(braking_envelope_mps(5, -3, 2), 5, kTol);
}

TEST(SpeedPlannerMaths, AccelForLimit) {
  // Far below the envelope: no braking asked for.
  EXPECT_GT(accel_for_limit(5, 5, 100, 2, 0.1), 0);
  // On the envelope: brake at the comfortable rate (to first order in dt).
  const double v = braking_envelope_mps(4, 30, 2);
  EXPECT_NEAR(accel_for_limit(v, 4, 30, 2, 0.1), -2, 0.05);
  // Seen too late: exactly the braking that meets the limit at the distance.
  EXPECT_NEAR(accel_for_limit(10, 0, 10, 2, 0.1), -5, kTol);
  // Already in the slower stretch: back to the limit within half a second.
  EXPECT_NEAR(accel_for_limit(6, 5, 0, 2, 0.1), -2, kTol);
  EXPECT_TRUE(std::isinf(accel_for_limit(6, std::numeric_limits<double>::infinity(), 5, 2, 0.1)));
}

TEST(CurvatureProfile, ArcGivesItsCurvatureStraightGivesZero) {
  const Path p = straight_then_arc(100, 8, M_PI / 2);
  const CurvatureProfile c(p);
  EXPECT_NEAR(c.at(50), 0, kTol);                        // on the straight
  EXPECT_NEAR(c.at(100 + 8 * M_PI / 4), 1.0 / 8, 0.01);  // in the middle of the arc
  EXPECT_NEAR(c.max_between(0, 90), 0, kTol);
  EXPECT_NEAR(c.max_between(0, 200), 1.0 / 8, 0.01);
}

TEST(CurvatureProfile, SharpCornerCountsAsATurnOverTheWindow) {
  // Two lane shapes joined at a right angle (a junction chord): 90 degrees over 8 m.
  const Path p({{0, 0}, {50, 0}, {50, 50}}, {});
  const CurvatureProfile c(p, 4.0);
  EXPECT_NEAR(c.at(50), (M_PI / 2) / 8, 1e-9);
  EXPECT_NEAR(c.at(40), 0, kTol);
}

// Closed loop: a car at 13 m/s before an 8 m radius turn brakes comfortably in time and
// enters it at its curve speed.
TEST(SpeedPlanner, BrakesAheadOfATightCurveAtAComfortableRate) {
  const Path path = straight_then_arc(200, 8, M_PI / 2);
  const CurvatureProfile curv(path);
  SpeedPlanner planner;
  const PlannerParams& pp = planner.params();
  VehicleParams vp;
  double s = 0, v = 13;
  double brake_start = -1, max_decel = 0, v_at_curve = -1;
  const double dt = 0.1, v_curve = curve_speed_mps(1.0 / 8, pp.lateral_accel_mps2);
  while (s < 200 + 8 * M_PI / 2) {
    PlanInput in;
    in.curvature = &curv;
    in.s_centre_m = s;
    in.speed_mps = v;
    in.dt_s = dt;
    const SpeedPlan plan = planner.plan(in);
    const double a = std::clamp(std::min(idm_accel(vp, v, plan.cruise_mps, INFINITY, 0),
                                         plan.accel_limit_mps2),
                                -vp.max_decel_mps2, vp.max_accel_mps2);
    if (a < -0.5 && brake_start < 0) brake_start = s;
    max_decel = std::max(max_decel, -a);
    s += v * dt + 0.5 * a * dt * dt;
    v = std::max(0.0, v + a * dt);
    // The car's centre is at the curve speed where the arc begins.
    if (v_at_curve < 0 && s >= 200) v_at_curve = v;
  }
  const double brake_dist = (13 * 13 - v_curve * v_curve) / (2 * pp.comfort_decel_mps2);
  EXPECT_GT(brake_start, 0);
  EXPECT_LT(brake_start, 200 - brake_dist + 0.5);  // braking starts in time ...
  EXPECT_GT(brake_start, 200 - brake_dist - 20);  // ... and not long before
  EXPECT_LE(max_decel, pp.comfort_decel_mps2 + 0.05);
  EXPECT_LE(v_at_curve, v_curve + 0.1);
  EXPECT_GT(v_at_curve, v_curve - 1.0);
}

// A scripted junction: one crossing whose link state and foes the test sets.
class ScriptedJunction : public JunctionOracle {
 public:
  LinkStatus status(const RouteCrossing&, bool with_foes) override {
    ++calls;
    LinkStatus s = next;
    if (!with_foes) {
      s.foe_arrival_s = std::numeric_limits<double>::infinity();
      s.foe_in_junction = false;
    }
    return s;
  }
  LinkStatus next;
  int calls = 0;
};

// A straight road with a junction whose stop line is at s = 100 (two 100 m edges).
struct StraightJunction {
  StraightJunction() {
    a.id = "a_0";
    a.edge_id = "a";
    a.shape = {{0, 0}, {100, 0}};
    a.length_m = 100;
    a.speed_limit_mps = 13.9;
    a.links = {{"b_0", false}};
    b.id = "b_0";
    b.edge_id = "b";
    b.shape = {{100, 0}, {200, 0}};
    b.length_m = 100;
    b.speed_limit_mps = 13.9;
    net.lanes = {a, b};
  }
  LaneGeometry a, b;
  RoadNetwork net;
};

// Drives the planner's speed (with IDM on a free road) along the straight for `seconds`,
// calling `each(t, s_front, v)` every step; returns the front bumper's arc length.
template <class F>
double drive_along(SpeedPlanner& planner, const RouteLanes& lanes, JunctionOracle& junction,
                   double& s, double& v, double seconds, F&& each) {
  VehicleParams vp;
  const double dt = 0.1;
  for (int i = 0; i < static_cast<int>(seconds / dt); ++i) {
    PlanInput in;
    in.lanes = &lanes;
    in.junctions = &junction;
    in.s_centre_m = s;
    in.speed_mps = v;
    in.dt_s = dt;
    const SpeedPlan plan = planner.plan(in);
    const double a = std::clamp(std::min(idm_accel(vp, v, plan.cruise_mps, INFINITY, 0),
                                         plan.accel_limit_mps2),
                                -vp.max_decel_mps2, vp.max_accel_mps2);
    s += std::max(0.0, v * dt + 0.5 * a * dt * dt);
    v = std::max(0.0, v + a * dt);
    each(i * dt, s + in.front_ahead_m, v);
  }
  return s + PlanInput{}.front_ahead_m;
}

TEST(RouteLanes, FindsTheCrossingAndTheSpeedLimits) {
  StraightJunction j;
  j.net.lanes[1].speed_limit_mps = 8;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ASSERT_EQ(lanes.crossings().size(), 1u);
  EXPECT_EQ(lanes.crossings()[0].from_lane, "a_0");
  EXPECT_EQ(lanes.crossings()[0].to_lane, "b_0");
  EXPECT_NEAR(lanes.crossings()[0].s_stop_m, 100, 1e-9);
  EXPECT_EQ(lanes.next_crossing(50), 0u);
  EXPECT_EQ(lanes.next_crossing(101), 1u);
  EXPECT_NEAR(lanes.speed_limit_at(50), 13.9, 1e-9);
  EXPECT_NEAR(lanes.speed_limit_at(150), 8, 1e-9);
  std::vector<RouteLanes::LimitChange> ch;
  lanes.limit_changes(0, 200, ch);
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_NEAR(ch[0].s_m, 100, 1e-3);
  EXPECT_NEAR(ch[0].speed_mps, 8, 1e-9);
}

TEST(SpeedPlanner, SlowsToALowerSpeedLimitBeforeReachingIt) {
  StraightJunction j;
  j.net.lanes[1].speed_limit_mps = 6;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ScriptedJunction junction;
  junction.next.state = 'M';
  SpeedPlanner planner;
  double s = 0, v = 13, v_at_limit = -1;
  drive_along(planner, lanes, junction, s, v, 20, [&](double, double front, double speed) {
    if (v_at_limit < 0 && front >= 100) v_at_limit = speed;
  });
  EXPECT_LE(v_at_limit, 6.05);
  EXPECT_GT(v_at_limit, 5.0);
  EXPECT_NEAR(v, 6, 0.1);  // and keeps to it
}

TEST(SpeedPlanner, WaitsAtTheLineWhileASlowVehicleJustBeyondTheJunctionLeavesNoRoom) {
  // On the priority road (nothing to yield to), a car stands 3 m past the junction: the ego
  // waits at the stop line instead of stopping across the junction behind it; once it has
  // moved on, the ego crosses.
  StraightJunction j;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ScriptedJunction junction;
  junction.next.state = 'M';
  SpeedPlanner planner;
  VehicleParams vp;
  double s = 0, v = 13, leader_rear = 103, max_front = 0;
  PlanReason reason = PlanReason::kCruise;
  auto run = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / 0.1); ++i) {
      PlanInput in;
      in.lanes = &lanes;
      in.junctions = &junction;
      in.s_centre_m = s;
      in.speed_mps = v;
      in.leader_rear_s_m = leader_rear;
      in.leader_speed_mps = 0;
      const SpeedPlan plan = planner.plan(in);
      if (plan.reason == PlanReason::kKeepClear) reason = plan.reason;
      const double gap = leader_rear - (s + in.front_ahead_m);
      const double a = std::clamp(std::min(idm_accel(vp, v, plan.cruise_mps, gap, 0),
                                           plan.accel_limit_mps2),
                                  -vp.max_decel_mps2, vp.max_accel_mps2);
      s += std::max(0.0, v * 0.1 + 0.5 * a * 0.01);
      v = std::max(0.0, v + a * 0.1);
      max_front = std::max(max_front, s + in.front_ahead_m);
    }
  };
  run(20);
  EXPECT_EQ(reason, PlanReason::kKeepClear);
  EXPECT_LT(v, 0.05);
  EXPECT_LE(max_front, 100.0);  // standing before the line, not in the junction
  EXPECT_STREQ(plan_reason_name(PlanReason::kKeepClear), "keep_clear");
  // (IDM alone stops it its standstill gap behind the car: past the line.)
  leader_rear = 300;
  run(8);
  EXPECT_GT(s, 110);
}

TEST(SpeedPlanner, StopsAtARedLightAndGoesOnGreen) {
  StraightJunction j;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ScriptedJunction junction;
  junction.next.state = 'r';
  SpeedPlanner planner;
  double s = 0, v = 13, max_front = 0, max_decel = 0, last_v = v;
  drive_along(planner, lanes, junction, s, v, 20, [&](double, double front, double speed) {
    max_front = std::max(max_front, front);
    max_decel = std::max(max_decel, (last_v - speed) / 0.1);
    last_v = speed;
  });
  EXPECT_LT(v, 0.05);                 // standing ...
  EXPECT_LE(max_front, 100.0);        // ... before the stop line
  EXPECT_GT(max_front, 100.0 - planner.params().stop_margin_m - 0.5);  // ... at the margin
  EXPECT_LE(max_decel, planner.params().comfort_decel_mps2 + 0.05);
  junction.next.state = 'G';
  drive_along(planner, lanes, junction, s, v, 8, [](double, double, double) {});
  EXPECT_GT(s, 110);  // across on green
}

TEST(SpeedPlanner, AmberTooCloseToStopComfortablyIsDrivenThrough) {
  StraightJunction j;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ScriptedJunction junction;
  junction.next.state = 'y';
  SpeedPlanner planner;
  // 13 m/s with 12 m to go would need 7 m/s^2: go on (and keep going when it turns red).
  double s = 100 - 12 - 2.25, v = 13, min_v = v;
  drive_along(planner, lanes, junction, s, v, 0.5, [&](double, double, double sp) {
    min_v = std::min(min_v, sp);
  });
  junction.next.state = 'r';
  drive_along(planner, lanes, junction, s, v, 2, [&](double, double, double sp) {
    min_v = std::min(min_v, sp);
  });
  EXPECT_GT(min_v, 12.0);
  EXPECT_GT(s, 100);
  // Far enough away, amber means stop.
  SpeedPlanner fresh;
  s = 0;
  v = 13;
  junction.next.state = 'y';
  drive_along(fresh, lanes, junction, s, v, 20, [](double, double, double) {});
  EXPECT_LT(v, 0.05);
  EXPECT_LT(s + 2.25, 100.0);
}

TEST(SpeedPlanner, YieldsToAPriorityFoeAndGoesWhenItHasPassed) {
  StraightJunction j;
  const RoadGraph g(j.net);
  const RouteLanes lanes(route_path_with_lanes(g, {"a", "b"}, 0));
  ScriptedJunction junction;
  junction.next.state = 'm';
  junction.next.foe_arrival_s = 3.0;  // a foe keeps arriving (a stream of traffic)
  junction.next.foe_distance_m = 40;
  SpeedPlanner planner;
  double s = 0, v = 10, max_front = 0;
  drive_along(planner, lanes, junction, s, v, 25, [&](double, double front, double) {
    max_front = std::max(max_front, front);
  });
  EXPECT_LT(v, 0.05);
  EXPECT_LE(max_front, 100.0);
  // A foe far away (15 s) leaves a gap: the car goes.
  junction.next.foe_arrival_s = 15;
  drive_along(planner, lanes, junction, s, v, 10, [](double, double, double) {});
  EXPECT_GT(s, 110);
  // With no foe at all a minor road is driven without stopping.
  SpeedPlanner fresh;
  junction.next.foe_arrival_s = std::numeric_limits<double>::infinity();
  s = 0;
  v = 10;
  double min_v = v;
  drive_along(fresh, lanes, junction, s, v, 15, [&](double, double, double sp) {
    min_v = std::min(min_v, sp);
  });
  EXPECT_GT(min_v, 9.0);
  EXPECT_GT(s, 110);
}

TEST(PlannerParams, ComeFromTheScenariosPlannerTable) {
  testing::ScratchDir dir("planner-keys");
  testing::write_text(dir.file("x.net.xml"), "<net/>");
  const std::string base = "[network]\nnet = \"x.net.xml\"\n";
  const Scenario d = parse_scenario(base, dir.file("s.toml"), dir.path().string());
  EXPECT_DOUBLE_EQ(d.planner.lateral_accel_mps2, 2.5);
  EXPECT_DOUBLE_EQ(d.planner.comfort_decel_mps2, 2.0);
  EXPECT_TRUE(d.planner.lane_speed_limits);
  const Scenario s = parse_scenario(base +
                                        "[planner]\nlateral_accel_mps2 = 3.5\n"
                                        "comfort_decel_mps2 = 1.5\nstop_decel_mps2 = 4\n"
                                        "stop_margin_m = 2\nyield_gap_s = 3\n"
                                        "lane_speed_limits = false\n",
                                    dir.file("s.toml"), dir.path().string());
  EXPECT_DOUBLE_EQ(s.planner.lateral_accel_mps2, 3.5);
  EXPECT_DOUBLE_EQ(s.planner.comfort_decel_mps2, 1.5);
  EXPECT_DOUBLE_EQ(s.planner.stop_decel_mps2, 4);
  EXPECT_DOUBLE_EQ(s.planner.stop_margin_m, 2);
  EXPECT_DOUBLE_EQ(s.planner.yield_gap_s, 3);
  EXPECT_FALSE(s.planner.lane_speed_limits);
  // Out of range: one error naming the file and the key.
  try {
    parse_scenario(base + "[planner]\nlateral_accel_mps2 = 0\n", dir.file("s.toml"),
                   dir.path().string());
    ADD_FAILURE() << "accepted a lateral acceleration of 0";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lateral_accel_mps2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace alvinn::drive
