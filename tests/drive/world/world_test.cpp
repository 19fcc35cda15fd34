// drive::World against real SUMO (libsumo). Each test runs in its own process under ctest.
#include "drive/world/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "common/error.h"
#include "drive/world/network_build.h"
#include "drive/world/route_planner.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

// The 1 km straight road of testing::write_straight_scenario, converted into `dir`.
Scenario straight(const ScratchDir& dir) {
  return convert_network(load_scenario(testing::write_straight_scenario(dir)), dir.file("net"));
}

TEST(World, ReadsTheRoadNetworkBackFromSumo) {
  ScratchDir dir("world-net");
  const Scenario s = straight(dir);
  World w(s, {});
  const RoadNetwork& net = w.road_network();
  const RoadGraph& g = w.graph();
  ASSERT_TRUE(g.has_edge("fwd"));
  ASSERT_TRUE(g.has_edge("back"));
  const LaneGeometry& l = *g.lanes("fwd")[0];
  EXPECT_EQ(l.id, "fwd_0");
  EXPECT_GT(l.width_m, 2.5);
  EXPECT_NEAR(l.length_m, 1000, 30);  // netconvert trims the ends at the junctions
  ASSERT_GE(l.shape.size(), 2u);
  // Driven in +x: the forward lane runs left to right.
  EXPECT_GT(l.shape.back().x, l.shape.front().x);
  EXPECT_FALSE(net.junctions.empty());
  EXPECT_LT(net.min.x, net.max.x);
  // A U-turn at the end of the road is flagged as such.
  bool turnaround = false;
  for (const auto& k : l.links) turnaround = turnaround || (k.turnaround && k.lane_id == "back_0");
  EXPECT_TRUE(turnaround);
  EXPECT_TRUE(g.successors("fwd", false).empty());
}

TEST(World, TrafficPosesAreCentresInRadians) {
  ScratchDir dir("world-traffic");
  const Scenario s = straight(dir);
  World w(s, {});
  w.add_ego({"fwd"}, 0);
  w.set_traffic(4);
  for (int i = 0; i < 20; ++i) w.step();
  EXPECT_NEAR(w.time_s(), 2.0, 1e-9);
  ASSERT_FALSE(w.vehicles().empty());
  const LaneGeometry& fwd = *w.graph().lanes("fwd")[0];
  const LaneGeometry& back = *w.graph().lanes("back")[0];
  for (const VehicleState& v : w.vehicles()) {
    EXPECT_NE(v.id, "ego");
    EXPECT_GT(v.length_m, 1.0);
    // Along the road, one way or the other; centred on one of the two lanes.
    const bool east = std::abs(v.heading_rad) < 0.05;
    const bool west = std::abs(std::abs(v.heading_rad) - M_PI) < 0.05;
    EXPECT_TRUE(east || west) << v.heading_rad;
    EXPECT_NEAR(v.y, east ? fwd.shape[0].y : back.shape[0].y, 0.05);
  }
}

TEST(World, EgoPlacedByPoseIsSeenAtItsCentre) {
  ScratchDir dir("world-ego");
  const Scenario s = straight(dir);
  World w(s, {});
  w.add_ego({"fwd"}, 0);
  w.step();
  const LaneGeometry& fwd = *w.graph().lanes("fwd")[0];
  // Put the ego 100 m down the road; a traffic car inserted behind it must stay behind it.
  w.set_ego({fwd.shape[0].x + 100, fwd.shape[0].y, 0, 0});
  w.step();
  w.set_traffic(1);
  for (int i = 0; i < 300; ++i) {
    w.set_ego({fwd.shape[0].x + 100, fwd.shape[0].y, 0, 0});
    w.step();
    for (const VehicleState& v : w.vehicles()) {
      if (std::abs(v.heading_rad) > 0.1) continue;  // oncoming
      if (v.x < fwd.shape[0].x + 100) {
        // A follower stops behind the standing ego (front bumper at +100 + 3.6 m).
        EXPECT_LT(v.x + 0.5 * v.length_m, fwd.shape[0].x + 100 - 0.9 + 0.5);
      }
    }
  }
}

TEST(World, SumoErrorsAfterStartNameTheScenarioFile) {
  ScratchDir dir("world-gone");
  const Scenario s = straight(dir);
  World w(s, {});
  w.add_ego({"fwd"}, 0);
  w.step();
  // Left alone near the end of its one-edge route, SUMO drives the ego off the network.
  const LaneGeometry& fwd = *w.graph().lanes("fwd")[0];
  w.set_ego({fwd.shape.back().x - 20, fwd.shape.back().y, 0, 20});
  for (int i = 0; i < 50; ++i) w.step();
  try {
    w.set_ego({fwd.shape[0].x + 10, fwd.shape[0].y, 0, 5});
    FAIL() << "SUMO placed an ego that had left";
  } catch (const Error& e) {
    // The user's file, not the network SUMO loaded (a scratch copy when the command built it).
    EXPECT_NE(std::string(e.what()).find("straight.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ego"), std::string::npos) << e.what();
  }
}

TEST(World, ForgetsVehiclesThatLeft) {
  ScratchDir dir("world-cache");
  testing::write_text(
      dir.file("flow.rou.xml"),
      "<routes><route id=\"r\" edges=\"fwd\"/>"
      "<flow id=\"f\" route=\"r\" begin=\"0\" end=\"60\" period=\"4\"/></routes>\n");
  Scenario with_flow = straight(dir);
  with_flow.route_files = {dir.file("flow.rou.xml")};
  World w(with_flow, {});
  std::set<std::string> seen;
  std::size_t most = 0;
  for (int i = 0; i < 1800; ++i) {  // 180 s: every vehicle of the flow drives the 1 km and leaves
    w.step();
    for (const VehicleState& v : w.vehicles()) seen.insert(v.id);
    most = std::max(most, w.vehicles().size());
    ASSERT_EQ(w.cached_vehicle_count(), w.vehicles().size()) << "at step " << i;
  }
  EXPECT_GE(seen.size(), 10u);
  EXPECT_LT(most, seen.size());
  EXPECT_TRUE(w.vehicles().empty());
  EXPECT_EQ(w.cached_vehicle_count(), 0u);
}

TEST(World, GarbageNetworkIsRefusedNamingTheFile) {
  ScratchDir dir("world-garbage");
  testing::write_text(dir.file("bad.net.xml"), "<net><edge id=\"x\"><lane/></edge>");
  Scenario s;
  s.net_file = dir.file("bad.net.xml");
  try {
    World w(s, {});
    FAIL() << "SUMO accepted a broken network";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.net.xml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace alvinn::drive
