// Route commands: derived from the route's geometry at junctions where it has a choice
// (generated networks through real netgenerate and SUMO, an OpenStreetMap extract through
// real netconvert, a hand-made fork), none on the hand-built tracks; the lane changes of the
// path have their own commands (change lane left / right), on the side the path moves to.
#include "drive/world/route_commands.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "drive/world/generated_networks.h"
#include "drive/world/network_build.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"
#include "tests/drive/world/osm_fixtures.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
using testing::write_text;

// The oracle, another computation than the lanes' chords: the route's centre line (Path)
// and its heading 3 m before the stop line against 3 m after the next edge begins. (Not the
// lanes' whole first-to-last directions: netconvert's OSM import joins a bend into an edge, so
// an edge may end in another direction than it started.)
RouteCommand oracle(const Path& p, const RouteLeg& leg, const RouteLeg& next) {
  const double turn =
      wrap_angle(p.heading_at(next.s_begin_m + 3.0) - p.heading_at(leg.s_end_m - 3.0));
  return command_for_turn(turn);
}

std::string shape_text(const LaneGeometry& l) {
  std::string t = l.id + " [";
  for (const Vec2& p : l.shape) t += "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")";
  return t + "]";
}

// Checks every junction of a planned route on `g`; returns the windows per command.
std::array<int, kRouteCommandCount> check_route_commands(const RoadGraph& g,
                                                         const std::vector<std::string>& route,
                                                         const std::string& what) {
  const RoutePath rp = route_path_with_lanes(g, route, 0);
  const RouteCommands rc(g, rp);
  std::array<int, kRouteCommandCount> count{};
  std::size_t w = 0;
  for (std::size_t i = 0; i + 1 < rp.legs.size(); ++i) {
    const RouteLeg& leg = rp.legs[i];
    const RouteLeg& next = rp.legs[i + 1];
    const bool choice = g.successors(leg.edge, false).size() > 1;
    const double mid = 0.5 * (leg.s_end_m + next.s_begin_m);  // inside the junction
    if (!choice) {
      EXPECT_EQ(rc.at(mid), RouteCommand::kFollowLane) << what << " at " << leg.edge;
      continue;
    }
    EXPECT_LT(w, rc.windows().size()) << what;
    if (w >= rc.windows().size()) break;
    const CommandWindow& win = rc.windows()[w++];
    EXPECT_EQ(win.from_edge, leg.edge);
    EXPECT_EQ(win.to_edge, next.edge);
    const RouteCommand want = oracle(rp.path, leg, next);
    EXPECT_EQ(win.command, want) << what << ": " << leg.edge << " -> " << next.edge << " turn "
                                 << win.turn_rad << ": " << shape_text(*leg.exit_lane) << " -> "
                                 << shape_text(*next.entry_lane);
    EXPECT_EQ(rc.at(mid), want) << what << " at " << leg.edge;
    // From kCommandLeadM before the stop line (or later) until the next edge begins.
    EXPECT_GE(win.s_begin_m, leg.s_end_m - kCommandLeadM - 1e-9);
    EXPECT_NEAR(win.s_end_m, next.s_begin_m, 1e-9);
    // After the junction: follow-lane, or a lane change of the next edge that begins within
    // kChangeLeadM of its start.
    const RouteCommand after = rc.at(next.s_begin_m + 0.5);
    if (next.change_begin_m >= 0 && next.change_begin_m - next.s_begin_m < kChangeLeadM + 0.5) {
      EXPECT_TRUE(after == RouteCommand::kFollowLane || after == RouteCommand::kChangeLeft ||
                  after == RouteCommand::kChangeRight)
          << what;
    } else {
      EXPECT_EQ(after, RouteCommand::kFollowLane) << what;
    }
    if (leg.change_end_m > 0) {
      EXPECT_GE(win.s_begin_m, leg.change_end_m);
    }
    if (win.s_begin_m > 0.5) {
      // Before the window: follow-lane, or the lane change it waited for (then the window
      // begins where the change ends).
      const RouteCommand before = rc.at(win.s_begin_m - 0.5);
      if (leg.change_end_m > 0 && std::abs(win.s_begin_m - leg.change_end_m) < 1e-9) {
        EXPECT_TRUE(before == RouteCommand::kChangeLeft || before == RouteCommand::kChangeRight)
            << what << " at " << leg.edge;
      } else {
        EXPECT_EQ(before, RouteCommand::kFollowLane) << what << " at " << leg.edge;
      }
    }
    ++count[static_cast<int>(want)];
  }
  EXPECT_EQ(w, rc.windows().size()) << what;
  return count;
}

class GeneratedCommands : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedCommands, TurnsMatchTheGeometryOfTheRoute) {
  std::string name = GetParam();
  for (char& c : name)
    if (c == ':' || c == '=') c = '-';
  ScratchDir dir("commands-" + name);
  GeneratedSpec spec;
  ASSERT_TRUE(parse_generated_name(GetParam(), spec));
  const Scenario s = prepare_generated_scenario(spec, dir.path().string());
  World w(s, {});
  std::array<int, kRouteCommandCount> total{};
  for (std::uint64_t seed : {1u, 2u}) {
    const auto route = auto_turning_route(w.graph(), 2500, seed, 0);
    const auto c = check_route_commands(w.graph(), route, GetParam());
    for (int k = 0; k < kRouteCommandCount; ++k) total[k] += c[k];
  }
  EXPECT_GE(total[1], 2) << "left turns on " << GetParam();
  EXPECT_GE(total[2], 2) << "right turns on " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedCommands,
                         ::testing::Values("grid:3", "spider:4:lanes=3", "random:5:signals=0"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == ':' || c == '=') c = '_';
                           return n;
                         });

TEST(OsmCommands, AnImportedTownGetsTurnsFromItsGeometry) {
  ScratchDir dir("commands-osm");
  write_text(dir.file("town.osm"), testing::osm_town());
  const Scenario s =
      convert_network(scenario_for_net(dir.file("town.osm"), 0, 1), dir.file("net_town"));
  World w(s, {});
  const auto route = auto_turning_route(w.graph(), 1500, 1, 0);
  const auto c = check_route_commands(w.graph(), route, "osm town");
  EXPECT_GE(c[1] + c[2], 2);
}

TEST(TrackCommands, TheHandBuiltTracksAreFollowLaneThroughout) {
  for (const char* track : {"oval", "country", "boulevard"}) {
    ScratchDir dir(std::string("commands-") + track);
    const Scenario s = convert_network(materialize_builtin(track, dir.file("b")), dir.file("net"));
    World w(s, {});
    const auto route = plan_ego_route(w.graph(), s, 2000, 1);
    const RouteCommands rc(w.graph(), route_path_with_lanes(w.graph(), route, 0));
    EXPECT_TRUE(rc.windows().empty()) << track << " has " << rc.windows().size() << " commands";
  }
}

// A hand-made fork (no SUMO): edge "a" (two lanes, 100 m along +x) whose right lane leads
// right and whose left lane leads left.
RoadNetwork fork() {
  RoadNetwork net;
  auto lane = [](std::string id, std::string edge, int index, std::vector<Vec2> shape) {
    LaneGeometry l;
    l.id = std::move(id);
    l.edge_id = std::move(edge);
    l.index = index;
    l.shape = std::move(shape);
    l.length_m =
        std::hypot(l.shape.back().x - l.shape.front().x, l.shape.back().y - l.shape.front().y);
    return l;
  };
  LaneGeometry a0 = lane("a_0", "a", 0, {{0, -1.6}, {100, -1.6}});
  LaneGeometry a1 = lane("a_1", "a", 1, {{0, 1.6}, {100, 1.6}});
  LaneGeometry r0 = lane("right_0", "right", 0, {{110, -11.6}, {110, -61.6}});
  LaneGeometry l0 = lane("left_0", "left", 0, {{110, 11.6}, {110, 61.6}});
  LaneGeometry s0 = lane("on_0", "on", 0, {{112, 1.6}, {200, 1.6}});
  a0.links.push_back({"right_0"});
  a1.links.push_back({"left_0"});
  a1.links.push_back({"on_0"});
  net.lanes = {a0, a1, r0, l0, s0};
  return net;
}

TEST(ForkCommands, LeftRightStraightAndTheLaneChangesHaveTheirOwnCommands) {
  const RoadNetwork net = fork();
  const RoadGraph g(net);
  {
    // From the right lane to the left turn: a lane change to the left first, with its own
    // command from kChangeLeadM before it until it is done.
    const RoutePath rp = route_path_with_lanes(g, {"a", "left"}, 0);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.windows().size(), 1u);
    const CommandWindow& w = rc.windows()[0];
    EXPECT_EQ(w.command, RouteCommand::kLeft);
    ASSERT_GT(rp.legs[0].change_end_m, 0);
    EXPECT_DOUBLE_EQ(w.s_begin_m, rp.legs[0].change_end_m);
    EXPECT_EQ(rc.at(rp.legs[0].change_begin_m + 1), RouteCommand::kChangeLeft);
    EXPECT_EQ(rc.at(rp.legs[0].change_begin_m - kChangeLeadM + 0.5), RouteCommand::kChangeLeft);
    EXPECT_EQ(rc.at(rp.legs[0].change_begin_m - kChangeLeadM - 0.5), RouteCommand::kFollowLane);
    EXPECT_EQ(rc.at(rp.legs[0].change_end_m - 0.1), RouteCommand::kChangeLeft);
    ASSERT_EQ(rc.change_windows().size(), 1u);
    EXPECT_DOUBLE_EQ(rc.change_windows()[0].s_end_m, rp.legs[0].change_end_m);
    EXPECT_EQ(rc.at(w.s_begin_m + 0.1), RouteCommand::kLeft);
    EXPECT_EQ(rc.at(rp.legs[1].s_begin_m + 0.1), RouteCommand::kFollowLane);
  }
  {
    const RoutePath rp = route_path_with_lanes(g, {"a", "right"}, 0);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.windows().size(), 1u);
    EXPECT_EQ(rc.windows()[0].command, RouteCommand::kRight);
    // No lane change: the command starts kCommandLeadM before the stop line.
    EXPECT_NEAR(rc.windows()[0].s_begin_m, rp.legs[0].s_end_m - kCommandLeadM, 1e-9);
    EXPECT_EQ(rc.at(rp.legs[0].s_end_m - kCommandLeadM - 1), RouteCommand::kFollowLane);
  }
  {
    const RoutePath rp = route_path_with_lanes(g, {"a", "on"}, 1);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.windows().size(), 1u);
    EXPECT_EQ(rc.windows()[0].command, RouteCommand::kStraight);
    EXPECT_TRUE(rc.change_windows().empty());
  }
  {
    // From the left lane to the right turn: a change to the right.
    const RoutePath rp = route_path_with_lanes(g, {"a", "right"}, 1);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.change_windows().size(), 1u);
    EXPECT_EQ(rc.change_windows()[0].command, RouteCommand::kChangeRight);
    EXPECT_EQ(rc.at(0.5 * (rp.legs[0].change_begin_m + rp.legs[0].change_end_m)),
              RouteCommand::kChangeRight);
  }
}

// The oracle for a lane change's direction, from the path alone: the side of the heading at
// the change's start that its end lies on.
bool path_moves_left(const Path& p, double s0, double s1) {
  const double h = p.heading_at(s0);
  const Vec2 a = p.point_at(s0), b = p.point_at(s1);
  return std::cos(h) * (b.y - a.y) - std::sin(h) * (b.x - a.x) > 0;
}

class GeneratedLaneChanges : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedLaneChanges, EachChangeOfThePathHasItsCommandAndItsSide) {
  std::string name = GetParam();
  for (char& c : name)
    if (c == ':' || c == '=') c = '-';
  ScratchDir dir("changes-" + name);
  GeneratedSpec spec;
  ASSERT_TRUE(parse_generated_name(GetParam(), spec));
  const Scenario s = prepare_generated_scenario(spec, dir.path().string());
  World w(s, {});
  int left = 0, right = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (int lane : {0, 1}) {
      const auto route = auto_turning_route(w.graph(), 2500, seed, lane);
      const RoutePath rp = route_path_with_lanes(w.graph(), route, lane);
      const RouteCommands rc(w.graph(), rp);
      ASSERT_EQ(rc.change_windows().size(), rc.lane_changes().size());
      double prev_end = -1;
      for (std::size_t i = 0; i < rc.lane_changes().size(); ++i) {
        const LaneChangeStretch& c = rc.lane_changes()[i];
        const CommandWindow& cw = rc.change_windows()[i];
        const bool want_left = path_moves_left(rp.path, c.s_begin_m, c.s_end_m);
        const RouteCommand want =
            want_left ? RouteCommand::kChangeLeft : RouteCommand::kChangeRight;
        EXPECT_EQ(cw.command, want) << GetParam() << " seed " << seed << " on " << c.edge;
        EXPECT_EQ(rc.at(0.5 * (c.s_begin_m + c.s_end_m)), want);
        EXPECT_EQ(rc.at(c.s_end_m - 0.05), want);
        EXPECT_LE(cw.s_begin_m, c.s_begin_m);
        EXPECT_GE(cw.s_begin_m, c.s_begin_m - kChangeLeadM - 1e-9);
        EXPECT_GT(cw.s_begin_m, prev_end);
        prev_end = cw.s_end_m;
        // Not inside a junction's window.
        for (const CommandWindow& jw : rc.windows()) {
          EXPECT_TRUE(cw.s_end_m <= jw.s_begin_m + 1e-9 || cw.s_begin_m >= jw.s_end_m - 1e-9)
              << GetParam() << " seed " << seed;
        }
        (want_left ? left : right) += 1;
      }
    }
  }
  EXPECT_GE(left, 1) << "left lane changes on " << GetParam();
  EXPECT_GE(right, 1) << "right lane changes on " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedLaneChanges,
                         ::testing::Values("grid:3", "spider:4:lanes=3"), [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == ':' || c == '=') c = '_';
                           return n;
                         });

TEST(RoutePlaces, WindowsLaneChangesCurvesAndStraightsOnTheForksPaths) {
  const RoadNetwork net = fork();
  const RoadGraph g(net);
  {
    // Right lane to the left turn: a lane change to the left, then the turn's window.
    const RoutePath rp = route_path_with_lanes(g, {"a", "left"}, 0);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.lane_changes().size(), 1u);
    const LaneChangeStretch& c = rc.lane_changes()[0];
    EXPECT_TRUE(c.left);
    EXPECT_EQ(c.lanes, 1);
    EXPECT_EQ(c.edge, "a");
    EXPECT_DOUBLE_EQ(c.s_begin_m, rp.legs[0].change_begin_m);
    EXPECT_DOUBLE_EQ(c.s_end_m, rp.legs[0].change_end_m);
    const CommandWindow& w = rc.windows()[0];
    // Before the change: lane following, told apart by the curvature given.
    EXPECT_EQ(rc.place_at(c.s_begin_m - 1, 0.0), RoutePlace::kStraightRoad);
    EXPECT_EQ(rc.place_at(c.s_begin_m - 1, 0.02), RoutePlace::kCurve);
    EXPECT_EQ(rc.place_at(c.s_begin_m - 1, kPlaceCurveMinPerM * 0.99), RoutePlace::kStraightRoad);
    // In the change (whatever the curvature) and in the window (which starts at its end).
    EXPECT_EQ(rc.place_at(0.5 * (c.s_begin_m + c.s_end_m), 0.0), RoutePlace::kLaneChange);
    EXPECT_EQ(rc.place_at(0.5 * (c.s_begin_m + c.s_end_m), 0.05), RoutePlace::kLaneChange);
    EXPECT_EQ(rc.place_at(w.s_begin_m + 0.1, 0.0), RoutePlace::kTurn);
    // The window's tail: a reset just after the junction still belongs to it.
    EXPECT_EQ(rc.place_at(w.s_end_m + kPlaceTailM - 0.5, 0.0), RoutePlace::kTurn);
    EXPECT_EQ(rc.place_at(w.s_end_m + kPlaceTailM + 0.5, 0.0), RoutePlace::kStraightRoad);
    EXPECT_EQ(rc.place_at(w.s_end_m + kPlaceTailM + 0.5, 0.03), RoutePlace::kCurve);
  }
  {
    // Left lane to the right turn: a change to the right.
    const RoutePath rp = route_path_with_lanes(g, {"a", "right"}, 1);
    const RouteCommands rc(g, rp);
    ASSERT_EQ(rc.lane_changes().size(), 1u);
    EXPECT_FALSE(rc.lane_changes()[0].left);
    const LaneChangeStretch& c = rc.lane_changes()[0];
    EXPECT_EQ(rc.place_at(0.5 * (c.s_begin_m + c.s_end_m), 0.0), RoutePlace::kLaneChange);
    // The change's own tail, before the window.
    if (rc.windows()[0].s_begin_m > c.s_end_m + kPlaceTailM) {
      EXPECT_EQ(rc.place_at(c.s_end_m + kPlaceTailM - 0.5, 0.0), RoutePlace::kLaneChange);
    }
  }
  {
    // Straight on from the left lane: no lane change, a straight window.
    const RoutePath rp = route_path_with_lanes(g, {"a", "on"}, 1);
    const RouteCommands rc(g, rp);
    EXPECT_TRUE(rc.lane_changes().empty());
    EXPECT_EQ(rc.place_at(rc.windows()[0].s_begin_m + 1, 0.0), RoutePlace::kJunctionStraight);
    EXPECT_EQ(rc.place_at(1.0, 0.0), RoutePlace::kStraightRoad);
  }
  EXPECT_STREQ(route_place_name(RoutePlace::kLaneChange), "lane_change");
}

TEST(CommandForTurn, ThirtyDegreesSplitStraightFromTurns) {
  EXPECT_EQ(command_for_turn(0.0), RouteCommand::kStraight);
  EXPECT_EQ(command_for_turn(0.4), RouteCommand::kStraight);
  EXPECT_EQ(command_for_turn(-0.4), RouteCommand::kStraight);
  EXPECT_EQ(command_for_turn(0.6), RouteCommand::kLeft);
  EXPECT_EQ(command_for_turn(-1.57), RouteCommand::kRight);
  EXPECT_EQ(command_for_turn(3.0), RouteCommand::kLeft);
  EXPECT_STREQ(route_command_name(2), "right");
  EXPECT_STREQ(route_command_name(5), "change_right");
  EXPECT_EQ(command_for_categories(4, 4), 0);
  EXPECT_EQ(command_for_categories(5, 4), 0);
  EXPECT_EQ(command_for_categories(3, 4), 3);
  EXPECT_EQ(command_for_categories(5, 6), 5);
  EXPECT_STREQ(route_command_name(9), "?");
}

}  // namespace
}  // namespace alvinn::drive
