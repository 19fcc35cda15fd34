// Interventions counted by where on the planned path they happened (EpisodeMetrics' places),
// on real SUMO: on a generated two-lane grid the driver takes the expert's label everywhere
// but in one kind of place, where it holds the wheel straight; the interventions land in
// that place, and the places add up to the interventions.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "drive/episodes/episode_runner.h"
#include "drive/episodes/stats.h"
#include "drive/world/generated_networks.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

struct Drove {
  EpisodeMetrics m;
  int stretches = 0;  // lane changes on the route
  int windows = 0;    // junction command windows on the route
};

// Drives grid:3 (2 lanes) with seed `seed`: the expert's label, except where
// place_at(centre) is `hold` (kLaneChange or kTurn), where the wheel is held straight.
Drove drive_holding(const ScratchDir& dir, RoutePlace hold, std::uint64_t seed) {
  GeneratedSpec spec;
  EXPECT_TRUE(parse_generated_name("grid:3", spec));
  const Scenario s = prepare_generated_scenario(spec, dir.path().string());
  EpisodeOptions opt;
  opt.seed = seed;
  opt.length_m = 1500;
  opt.traffic_vehicles = 0;
  Drove d;
  EpisodeRunner runner(s, opt);
  runner.begin();
  d.stretches = static_cast<int>(runner.commands().lane_changes().size());
  d.windows = static_cast<int>(runner.commands().windows().size());
  while (!runner.done()) {
    const Sensed& sensed = runner.sense();
    const double s_centre = runner.context().on_route->s_m + opt.vehicle.centre_offset_m();
    RoutePlace at = runner.commands().place_at(s_centre, 0.0);
    if (at == RoutePlace::kJunctionStraight) at = RoutePlace::kTurn;
    runner.act(at == hold ? 0.0 : sensed.expert_curvature_per_m);
    runner.advance();
    runner.judge();
  }
  d.m = runner.metrics();
  return d;
}

TEST(InterventionPlaces, HoldingStraightThroughTheLaneChangesIsCountedThere) {
  ScratchDir dir("places-lane-change");
  const Drove d = drive_holding(dir, RoutePlace::kLaneChange, 4);
  ASSERT_GE(d.stretches, 1) << "the route needs a lane change for this test";
  const EpisodeMetrics& m = d.m;
  EXPECT_GE(m.interventions_lane_change, 1);
  EXPECT_EQ(m.interventions_by_place(), m.interventions);
  EXPECT_GE(m.interventions_lane_change, m.interventions - 1) << intervention_places_text(m);
  // Written and read back (stats.json) with the places.
  const EpisodeMetrics back = metrics_from_json(metrics_to_json(m));
  EXPECT_EQ(back.interventions_lane_change, m.interventions_lane_change);
  EXPECT_TRUE(same_infractions(back, m));
}

TEST(InterventionPlaces, HoldingStraightThroughTheJunctionsIsCountedThere) {
  ScratchDir dir("places-turn");
  const Drove d = drive_holding(dir, RoutePlace::kTurn, 4);
  ASSERT_GE(d.windows, 2);
  const EpisodeMetrics& m = d.m;
  EXPECT_GE(m.interventions_turn, 1) << intervention_places_text(m);
  EXPECT_EQ(m.interventions_lane_change, 0) << intervention_places_text(m);
  EXPECT_EQ(m.interventions_by_place(), m.interventions);
  EXPECT_GE(m.interventions_turn + m.interventions_junction_straight, m.interventions - 1)
      << intervention_places_text(m);
}

TEST(InterventionPlaces, OlderResultsReadAsNoPlaceAndTheTextSaysSo) {
  EpisodeMetrics m;
  m.distance_m = 1000;
  m.elapsed_s = 100;
  m.interventions = 4;
  m.interventions_turn = 1;
  m.interventions_lane_change = 2;
  nlohmann::json j = metrics_to_json(m);
  EXPECT_EQ(intervention_places_text(m),
            "turn 1, junction straight 0, lane change 2, curve 0, straight road 0; 1 not placed");
  for (const char* key :
       {"interventions_turn", "interventions_junction_straight", "interventions_lane_change",
        "interventions_curve", "interventions_straight_road"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    j.erase(key);
  }
  const EpisodeMetrics old = metrics_from_json(j);
  EXPECT_EQ(old.interventions, 4);
  EXPECT_EQ(old.interventions_by_place(), 0);
  // More by place than interventions is refused by the checked reader.
  j["interventions_curve"] = 9;
  Problems p;
  metrics_from_json_checked(j, "x.json", p);
  EXPECT_FALSE(p.empty());
}

}  // namespace
}  // namespace alvinn::drive
