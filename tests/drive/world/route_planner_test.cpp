// Routes through junctions: planned routes on generated networks (real netgenerate, real
// SUMO through libsumo), routes between two edges, given routes, lane choice before a
// junction (on a hand-made network and on the town), and the hand-built tracks' paths kept
// exactly as they were.
#include "drive/world/route_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <string>

#include "common/error.h"
#include "drive/world/generated_networks.h"
#include "drive/world/network_build.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::error_of;
using testing::ScratchDir;

double route_length(const RoadGraph& g, const std::vector<std::string>& route) {
  double len = 0;
  for (const auto& e : route) len += g.length_m(e);
  return len;
}

Scenario generated(const std::string& name, const ScratchDir& dir) {
  GeneratedSpec spec;
  EXPECT_TRUE(parse_generated_name(name, spec));
  return prepare_generated_scenario(spec, dir.path().string());
}

// A hand-made two-lane edge "a" (100 m along +x) whose right lane goes on to "right" and
// whose left lane goes on to "left", each 50 m long and one lane wide, with a 10 m junction
// between them. Pure geometry: no SUMO.
RoadNetwork fork_network() {
  RoadNetwork net;
  auto lane = [](std::string id, std::string edge, int index, std::vector<Vec2> shape) {
    LaneGeometry l;
    l.id = std::move(id);
    l.edge_id = std::move(edge);
    l.index = index;
    l.shape = std::move(shape);
    l.width_m = 3.2;
    l.length_m =
        std::hypot(l.shape.back().x - l.shape.front().x, l.shape.back().y - l.shape.front().y);
    return l;
  };
  LaneGeometry a0 = lane("a_0", "a", 0, {{0, -1.6}, {100, -1.6}});
  LaneGeometry a1 = lane("a_1", "a", 1, {{0, 1.6}, {100, 1.6}});
  LaneGeometry r0 = lane("right_0", "right", 0, {{110, -11.6}, {110, -61.6}});
  LaneGeometry l0 = lane("left_0", "left", 0, {{110, 11.6}, {110, 61.6}});
  a0.links.push_back({"right_0"});
  a1.links.push_back({"left_0"});
  net.lanes = {a0, a1, r0, l0};
  return net;
}

TEST(LanePlan, ChangesToTheLaneThatLeadsOnBeforeTheJunction) {
  const RoadNetwork net = fork_network();
  const RoadGraph g(net);
  EXPECT_TRUE(g.connected("a", "left"));
  // Starting on the right lane, a left turn needs the left lane: the change is made on "a"
  // and finished before its end, and the path crosses the junction on a curve.
  const RoutePath rp = route_path_with_lanes(g, {"a", "left"}, 0);
  ASSERT_EQ(rp.legs.size(), 2u);
  const RouteLeg& a = rp.legs[0];
  EXPECT_EQ(a.entry_lane->id, "a_0");
  EXPECT_EQ(a.exit_lane->id, "a_1");
  ASSERT_GE(a.change_begin_m, 0.0);
  EXPECT_LT(a.change_begin_m, a.change_end_m);
  EXPECT_LE(a.change_end_m, a.s_end_m - 10.0);         // done well before the junction
  EXPECT_GE(a.change_end_m - a.change_begin_m, 30.0);  // not a swerve
  const Path& p = rp.path;
  EXPECT_NEAR(p.point_at(a.change_begin_m - 1).y, -1.6, 1e-9);  // still on the right lane
  EXPECT_NEAR(p.point_at(a.change_end_m + 1).y, 1.6, 1e-9);     // on the left lane
  EXPECT_NEAR(p.point_at(a.s_end_m).x, 100, 1e-9);
  EXPECT_EQ(rp.legs[1].entry_lane->id, "left_0");
  EXPECT_GT(a.turn_rad, 1.4);  // a left turn
  // Smooth: no corner sharper than a 5 m radius anywhere, the junction included.
  EXPECT_LT(p.max_curvature(0, p.length_m()), 0.2);
  // The same route from the left lane needs no change; to the right from the left lane does.
  EXPECT_LT(route_path_with_lanes(g, {"a", "left"}, 1).legs[0].change_begin_m, 0.0);
  const RoutePath right = route_path_with_lanes(g, {"a", "right"}, 1);
  EXPECT_EQ(right.legs[0].exit_lane->id, "a_0");
  EXPECT_LT(right.legs[0].turn_rad, -1.4);
  EXPECT_NEAR(right.path.point_at(right.legs[0].s_end_m).y, -1.6, 1e-9);
}

TEST(LanePlan, LanesClosedToTheVehicleClassAreNotDriven) {
  RoadNetwork net = fork_network();
  net.lanes[1].allowed = {"bus"};  // a_1 is a bus lane: nothing leads to "left" for a car
  const RoadGraph cars(net);
  EXPECT_FALSE(cars.connected("a", "left"));
  EXPECT_EQ(cars.lanes("a").size(), 1u);
  EXPECT_TRUE(shortest_route(cars, "a", "left").empty());
  const RoadGraph buses(net, "bus");
  EXPECT_EQ(buses.vehicle_class(), "bus");
  EXPECT_EQ(shortest_route(buses, "a", "left"), (std::vector<std::string>{"a", "left"}));
}

// Acceptance: on each generated family, a planned route of more than 2 km turns left and
// right, never enters a dead end, and its path has no gap.
class GeneratedRoute : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedRoute, TurnsBothWaysAndNeverReachesADeadEnd) {
  std::string name = GetParam();
  for (char& c : name)
    if (c == ':' || c == '=') c = '-';  // SUMO's tools read NAME:PORT in a path
  ScratchDir dir("route-" + name);
  const Scenario s = generated(GetParam(), dir);
  World w(s, {});
  const RoadGraph& g = w.graph();
  const std::vector<std::string> core = endless_core(g);
  ASSERT_FALSE(core.empty());
  const std::set<std::string> in_core(core.begin(), core.end());
  for (std::uint64_t seed : {1u, 2u}) {
    const std::vector<std::string> route = auto_turning_route(g, 2500, seed, 0);
    EXPECT_TRUE(check_route(g, route, false).empty());
    EXPECT_GE(route_length(g, route), 2500);
    int left = 0, right = 0, straight = 0;
    const RoutePath rp = route_path_with_lanes(g, route, 0);
    for (std::size_t i = 0; i < route.size(); ++i) {
      // Every edge leads on without a U-turn, inside the part of the network that does.
      EXPECT_TRUE(in_core.count(route[i])) << route[i];
      EXPECT_FALSE(g.successors(route[i], false).empty()) << route[i];
      const double turn = rp.legs[i].turn_rad;
      if (i + 1 == route.size()) continue;
      (turn > 0.5 ? left : turn < -0.5 ? right : straight) += 1;
    }
    EXPECT_GE(left, 2) << GetParam() << " seed " << seed;
    EXPECT_GE(right, 2) << GetParam() << " seed " << seed;
    const Path& p = rp.path;
    EXPECT_GE(p.length_m(), 2000);
    // No kink anywhere (a junction is crossed on a curve, not a corner), and each edge's
    // part of the path starts where its lane starts.
    for (std::size_t i = 2; i < p.points().size(); ++i) {
      const Vec2 a = p.points()[i - 2], b = p.points()[i - 1], c = p.points()[i];
      const double turn =
          wrap_angle(std::atan2(c.y - b.y, c.x - b.x) - std::atan2(b.y - a.y, b.x - a.x));
      ASSERT_LT(std::abs(turn), 0.8) << "a corner in the path at point " << i;
    }
    for (std::size_t i = 1; i < rp.legs.size(); ++i) {
      const Vec2 at = p.point_at(rp.legs[i].s_begin_m), want = rp.legs[i].entry_lane->shape[0];
      ASSERT_LT(std::hypot(at.x - want.x, at.y - want.y), 0.01) << route[i];
      const Vec2 from = p.point_at(rp.legs[i - 1].s_end_m);
      // The crossing is no detour: at most 1.6 times the straight line across.
      EXPECT_LE(rp.legs[i].s_begin_m - rp.legs[i - 1].s_end_m,
                1.6 * std::hypot(want.x - from.x, want.y - from.y) + 1e-6);
    }
    // The lane changes of the plan each end on a lane that leads to the next edge.
    for (std::size_t i = 0; i + 1 < rp.legs.size(); ++i) {
      const auto onward = g.lanes_to(route[i], route[i + 1]);
      EXPECT_NE(std::find(onward.begin(), onward.end(), rp.legs[i].exit_lane), onward.end());
    }
  }
  // Another seed, another route; the same seed, the same route.
  EXPECT_NE(auto_turning_route(g, 2500, 1, 0), auto_turning_route(g, 2500, 2, 0));
  EXPECT_EQ(auto_turning_route(g, 2500, 3, 0), auto_turning_route(g, 2500, 3, 0));
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedRoute,
                         ::testing::Values("grid:3", "spider:4:lanes=3", "random:5:signals=0"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == ':' || c == '=') c = '_';
                           return n;
                         });

TEST(EgoRoute, FromToIsTheShortestRouteAndNoRouteFailsNamingTheFile) {
  ScratchDir dir("route-fromto");
  Scenario s = convert_network(materialize_builtin("town", dir.file("b")), dir.file("net"));
  World w(s, {});
  const RoadGraph& g = w.graph();
  s.ego_start_edge = "j00_j10";
  s.ego_destination = "j42_j43";
  const auto route = plan_ego_route(g, s, 2000, 1);
  ASSERT_GE(route.size(), 2u);
  EXPECT_EQ(route.front(), "j00_j10");
  EXPECT_EQ(route.back(), "j42_j43");
  EXPECT_TRUE(check_route(g, route, false).empty());
  // The shortest way across the grid: 4 blocks east and 3 north (plus the last edge).
  EXPECT_LT(route_length(g, route), 4 * 150 + 4 * 130 + 60);

  s.ego_destination = "nosuchedge";
  std::string msg = error_of([&] { plan_ego_route(g, s, 2000, 1); });
  EXPECT_NE(msg.find("town.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'nosuchedge'"), std::string::npos) << msg;
  s.ego_start_edge = "j10_j00";
  s.ego_destination = "j10_j00";
  EXPECT_EQ(plan_ego_route(g, s, 2000, 1), std::vector<std::string>{"j10_j00"});

  s.ego_start_edge.clear();
  s.ego_destination.clear();
  s.ego_route = {"j00_j10", "j30_j31"};
  msg = error_of([&] { plan_ego_route(g, s, 2000, 1); });
  EXPECT_NE(msg.find("town.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not lead to 'j30_j31'"), std::string::npos) << msg;
  s.ego_route = {"j00_j10", "j10_j20", "j20_j21"};
  EXPECT_EQ(plan_ego_route(g, s, 2000, 1), s.ego_route);  // given, not looped: as it is
}

TEST(EgoRoute, NoRouteBetweenTwoEdgesIsOneClearError) {
  ScratchDir dir("route-none");
  // The straight road has no U-turn the ego drives: "back" cannot be reached from "fwd".
  Scenario s =
      convert_network(load_scenario(testing::write_straight_scenario(dir)), dir.file("net"));
  World w(s, {});
  s.ego_route.clear();
  s.ego_start_edge = "fwd";
  s.ego_destination = "back";
  const std::string msg = error_of([&] { plan_ego_route(w.graph(), s, 2000, 1); });
  EXPECT_NE(msg.find("straight.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no route from edge 'fwd' to edge 'back'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("passenger"), std::string::npos) << msg;
  // A start edge that does not exist is named too.
  s.ego_start_edge = "nowhere";
  EXPECT_NE(error_of([&] { plan_ego_route(w.graph(), s, 2000, 1); }).find("'nowhere'"),
            std::string::npos);
}

// Lane choice on a real network: the town's avenues have two lanes, and SUMO turns left
// only from the left one, so routes there change lanes before their junctions.
TEST(EgoRoute, TownRoutesChangeLanesBeforeTheirJunctions) {
  ScratchDir dir("route-town-lanes");
  const Scenario s = convert_network(materialize_builtin("town", dir.file("b")), dir.file("net"));
  World w(s, {});
  const RoadGraph& g = w.graph();
  int changes = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto route = auto_turning_route(g, 3000, seed, 0);
    const RoutePath rp = route_path_with_lanes(g, route, 0);
    for (std::size_t i = 0; i + 1 < rp.legs.size(); ++i) {
      const RouteLeg& leg = rp.legs[i];
      if (leg.entry_lane == leg.exit_lane) continue;
      ++changes;
      const auto onward = g.lanes_to(route[i], route[i + 1]);
      EXPECT_NE(std::find(onward.begin(), onward.end(), leg.exit_lane), onward.end());
      // Finished before the stop line, on the exit lane's own centre line there.
      EXPECT_LE(leg.change_end_m, leg.s_end_m - 5.0);
      const Vec2 end = rp.path.point_at(leg.s_end_m), want = leg.exit_lane->shape.back();
      EXPECT_LT(std::hypot(end.x - want.x, end.y - want.y), 0.01);
      const Vec2 start = rp.path.point_at(leg.s_begin_m), was = leg.entry_lane->shape.front();
      EXPECT_LT(std::hypot(start.x - was.x, start.y - was.y), 0.01);
    }
  }
  EXPECT_GE(changes, 2);
}

// The hand-built tracks' centre lines exactly as the planner drew them before it changed
// lanes or curved across junctions (the default experiment's published results depend on
// them): each edge's chosen lane shape, joined end to end.
Path reference_track_path(const RoadGraph& g, const std::vector<std::string>& route, int lane) {
  std::vector<Vec2> pts;
  std::vector<double> widths;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const auto& lanes = g.lanes(route[i]);
    const int want = std::clamp(lane, 0, static_cast<int>(lanes.size()) - 1);
    const LaneGeometry* chosen = lanes[want];
    if (i + 1 < route.size()) {
      int best_d = 1 << 30;
      for (const LaneGeometry* l : lanes) {
        bool leads = false;
        for (const LaneLink& k : l->links)
          for (const LaneGeometry* nl : g.lanes(route[i + 1])) leads = leads || nl->id == k.lane_id;
        const int d = std::abs(l->index - want);
        if (leads && d < best_d) {
          best_d = d;
          chosen = l;
        }
      }
    }
    for (const Vec2& p : chosen->shape) {
      pts.push_back(p);
      widths.push_back(chosen->width_m);
    }
  }
  return Path(std::move(pts), std::move(widths));
}

class Track : public ::testing::TestWithParam<std::string> {};

TEST_P(Track, PathIsTheSameAsBefore) {
  ScratchDir dir("route-track-" + GetParam());
  const Scenario s =
      convert_network(materialize_builtin(GetParam(), dir.file("b")), dir.file("net"));
  World w(s, {});
  const auto route = plan_ego_route(w.graph(), s, 2300, 1);
  EXPECT_EQ(route, repeat_route(w.graph(), s.ego_route, s.ego_loop, 2300));
  for (int lane = 0; lane < 3; ++lane) {
    const Path now = route_path(w.graph(), route, lane);
    const Path before = reference_track_path(w.graph(), route, lane);
    ASSERT_EQ(now.points().size(), before.points().size()) << "lane " << lane;
    for (std::size_t i = 0; i < now.points().size(); ++i) {
      ASSERT_EQ(now.points()[i].x, before.points()[i].x) << i;
      ASSERT_EQ(now.points()[i].y, before.points()[i].y) << i;
    }
    EXPECT_EQ(now.length_m(), before.length_m());
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, Track, ::testing::Values("oval", "country", "boulevard"));

}  // namespace
}  // namespace alvinn::drive
