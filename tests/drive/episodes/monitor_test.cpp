#include "drive/episodes/monitor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace alvinn::drive {
namespace {

TEST(Boxes, OverlapAndSeparation) {
  const Box a{{0, 0}, 0, 4.5, 1.8};
  EXPECT_TRUE(boxes_overlap(a, Box{{4.0, 0}, 0, 4.5, 1.8}));
  EXPECT_FALSE(boxes_overlap(a, Box{{4.6, 0}, 0, 4.5, 1.8}));
  EXPECT_FALSE(boxes_overlap(a, Box{{0, 1.9}, 0, 4.5, 1.8}));
  EXPECT_TRUE(boxes_overlap(a, Box{{0, 1.7}, 0, 4.5, 1.8}));
  // A rotated box whose corner pokes into a's side.
  EXPECT_TRUE(boxes_overlap(a, Box{{0, 2.3}, M_PI / 4, 2.0, 2.0}));
  // Corner-near but separated along a's diagonal: only the rotated axis separates them.
  EXPECT_FALSE(boxes_overlap(a, Box{{2.85, 1.5}, M_PI / 4, 1.0, 1.0}));
}

TEST(Metrics, AutonomyFollowsPilotNetFormula) {
  EpisodeMetrics m;
  m.elapsed_s = 600;
  m.interventions = 10;
  m.distance_m = 5000;
  EXPECT_NEAR(m.autonomy_pct(), (1 - 10 * 6.0 / 600) * 100, 1e-12);
  EXPECT_NEAR(m.interventions_per_km(), 2.0, 1e-12);
  m.interventions = 0;
  EXPECT_NEAR(m.autonomy_pct(), 100.0, 1e-12);
}

TEST(Monitor, OffsetBeyondLimitIsAnIntervention) {
  Monitor mon({1.0, true});
  EpisodeMetrics m;
  PathProjection p;
  p.lateral_m = 0.5;
  const Box ego{{0, 0.5}, 0, 4.5, 1.8};
  EXPECT_FALSE(mon.assess(ego, p, 1.6, {}, m).intervention);
  p.lateral_m = -1.2;
  const Assessment a = mon.assess(ego, p, 1.6, {}, m);
  EXPECT_TRUE(a.intervention);
  EXPECT_TRUE(a.lane_departure);
  EXPECT_EQ(m.interventions, 1);
  EXPECT_EQ(m.lane_departures, 1);
  EXPECT_NEAR(m.max_abs_offset_m, 1.2, 1e-12);
  EXPECT_NEAR(m.sum_abs_offset_m, 1.7, 1e-12);
}

TEST(Monitor, OneLongContactIsOneCollision) {
  Monitor mon({1.0, true});
  EpisodeMetrics m;
  PathProjection p;
  const Box ego{{0, 0}, 0, 4.5, 1.8};
  VehicleState other;
  other.id = "t1";
  other.x = 4.0;
  other.length_m = 4.5;
  other.width_m = 1.8;
  const std::vector<VehicleState> traffic = {other};
  EXPECT_TRUE(mon.assess(ego, p, 1.6, traffic, m).collision);
  EXPECT_FALSE(mon.assess(ego, p, 1.6, traffic, m).collision);
  EXPECT_FALSE(mon.assess(ego, p, 1.6, {}, m).collision);
  EXPECT_TRUE(mon.assess(ego, p, 1.6, traffic, m).collision);
  EXPECT_EQ(m.collisions, 2);
  EXPECT_EQ(m.interventions, 2);
}

TEST(Monitor, TheFirstInterventionKeepsTheDistanceItHappenedAt) {
  Monitor mon({1.0, true});
  EpisodeMetrics m;
  PathProjection p;
  const Box ego{{0, 0}, 0, 4.5, 1.8};
  m.distance_m = 120;
  mon.assess(ego, p, 1.6, {}, m);
  EXPECT_LT(m.first_intervention_m, 0);  // none yet: censored
  m.distance_m = 250.5;
  p.lateral_m = 1.3;
  EXPECT_TRUE(mon.assess(ego, p, 1.6, {}, m).intervention);
  EXPECT_DOUBLE_EQ(m.first_intervention_m, 250.5);
  m.distance_m = 400;
  EXPECT_TRUE(mon.assess(ego, p, 1.6, {}, m).intervention);
  EXPECT_EQ(m.interventions, 2);
  EXPECT_DOUBLE_EQ(m.first_intervention_m, 250.5);  // the second does not move it
}

TEST(Monitor, CollisionNeedNotIntervene) {
  Monitor mon({1.0, false});
  EpisodeMetrics m;
  PathProjection p;
  VehicleState other;
  other.id = "t1";
  EXPECT_TRUE(mon.assess(Box{{0, 0}, 0, 4.5, 1.8}, p, 1.6, {other}, m).collision);
  EXPECT_EQ(m.interventions, 0);
}

}  // namespace
}  // namespace alvinn::drive
