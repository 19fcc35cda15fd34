// drive::World against real SUMO (libsumo). Each test runs in its own process under ctest.
#include "drive/world/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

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

// SUMO's right of way sees the ego: placed by pose on its route's lane (set_ego), it is a
// vehicle approaching the junction on the major road, so a car on the minor road that would
// reach the junction at the same time waits at its line until the ego is across. (Placed by
// position alone, keepRoute 2, the ego was off the network in the junction and the car drove
// into it there.)
TEST(World, TrafficOnAMinorRoadGivesWayToTheEgo) {
  ScratchDir dir("world-yield");
  testing::write_text(
      dir.file("y.nod.xml"),
      "<nodes><node id=\"w\" x=\"0\" y=\"200\"/><node id=\"j\" x=\"200\" y=\"200\" "
      "type=\"priority\"/><node id=\"e\" x=\"400\" y=\"200\"/><node id=\"s\" x=\"200\" "
      "y=\"0\"/><node id=\"n\" x=\"200\" y=\"400\"/></nodes>");
  testing::write_text(
      dir.file("y.edg.xml"),
      "<edges>"
      "<edge id=\"wj\" from=\"w\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
      "<edge id=\"je\" from=\"j\" to=\"e\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
      "<edge id=\"sj\" from=\"s\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
      "<edge id=\"jn\" from=\"j\" to=\"n\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
      "</edges>");
  testing::write_text(dir.file("foe.rou.xml"),
                      "<routes><vType id=\"steady\" maxSpeed=\"10\" sigma=\"0\" "
                      "speedFactor=\"1\"/><vehicle id=\"foe\" type=\"steady\" depart=\"0\" "
                      "departPos=\"80\" departSpeed=\"10\"><route edges=\"sj jn\"/></vehicle>"
                      "</routes>");
  testing::write_text(dir.file("s.toml"),
                      "name = \"s\"\n[network]\nnodes = \"y.nod.xml\"\nedges = \"y.edg.xml\"\n"
                      "[traffic]\nroutes = [\"foe.rou.xml\"]\n[ego]\nroute = [\"wj\", \"je\"]\n");
  const Scenario s = convert_network(load_scenario(dir.file("s.toml")), dir.file("net"));
  World w(s, {});
  w.add_ego({"wj", "je"}, 0);
  // The ego at 5 m/s on the major road (y = 198.4, x = 196 at its stop line); its front
  // reaches the line at ~12 s, when the foe (10 m/s, 114 m from its line) would too.
  const double v = 5, y = 198.4, front = WorldOptions{}.ego_front_offset_m;
  double x = 130, foe_min_v = 99, foe_enters_s = -1, ego_clear_s = -1;
  bool overlap = false;
  for (int i = 0; i < 300; ++i) {
    x += v * w.step_s();
    w.set_ego({x, y, 0, v});
    w.step();
    // The ego's body covers [x - 0.9, x + front]; the foe's lane is x in [200, 203.2].
    const bool ego_on_foe_lane = x + front > 200 && x - 0.9 < 203.2;
    if (ego_clear_s < 0 && x - 0.9 > 203.2) ego_clear_s = w.time_s();
    for (const VehicleState& f : w.vehicles()) {
      if (f.id != "foe") continue;
      const double f_front = f.y + 0.5 * f.length_m, f_back = f.y - 0.5 * f.length_m;
      if (f_front < 192.8) foe_min_v = std::min(foe_min_v, f.speed_mps);
      if (foe_enters_s < 0 && f_front > 196.8) foe_enters_s = w.time_s();
      // On the ego's lane (y in [196.8, 200]) while the ego is on the foe's.
      if (ego_on_foe_lane && f_front > 196.8 && f_back < 200) overlap = true;
    }
  }
  EXPECT_LT(foe_min_v, 1.0);  // it waited at its line
  EXPECT_FALSE(overlap);
  ASSERT_GT(ego_clear_s, 0);
  EXPECT_GT(foe_enters_s, ego_clear_s - 1.0);  // and went once the ego was (nearly) across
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

// In a junction without internal lanes SUMO holds the ego at the end of the lane it came by
// (set_ego) until its rear is on the next edge. In a 45 degree left turn from the right lane
// of three the front swings nearer to the left lane's end than to its own; SUMO must still
// have the ego on the right lane, where the car following it waits behind it. (With the lane
// nearest to the front, SUMO had the ego on the left lane: the follower saw no leader and
// jumped across the junction into the ego, spider:11:lanes=3:signals=0 at 26.5 s.)
TEST(World, EgoInAJunctionStaysOnTheLaneItCameBy) {
  ScratchDir dir("world-held-lane");
  // A spider-like junction: roads from the west-north-west and to the east-north-east meet
  // at 135 degrees (the major road, a 45 degree left bend), a minor road from the south.
  testing::write_text(
      dir.file("h.nod.xml"),
      "<nodes><node id=\"a\" x=\"-184.8\" y=\"76.5\"/><node id=\"j\" x=\"0\" y=\"0\" "
      "type=\"priority\"/><node id=\"b\" x=\"184.8\" y=\"76.5\"/><node id=\"c\" x=\"0\" "
      "y=\"-200\"/></nodes>");
  std::string edges = "<edges>";
  for (const char* e : {"a j 3", "j b 3", "b j 3", "j a 3", "c j 1", "j c 1"}) {
    const std::string d(e);
    edges += "<edge id=\"" + d.substr(0, 1) + d.substr(2, 1) + "\" from=\"" + d.substr(0, 1) +
             "\" to=\"" + d.substr(2, 1) + "\" numLanes=\"3\" speed=\"13.9\" priority=\"" +
             d.substr(4, 1) + "\"/>";
  }
  testing::write_text(dir.file("h.edg.xml"), edges + "</edges>");
  testing::write_text(
      dir.file("follow.rou.xml"),
      "<routes><vType id=\"steady\" maxSpeed=\"14\" sigma=\"0\" speedFactor=\"1\" "
      "lcSpeedGain=\"0\" lcKeepRight=\"0\" lcStrategic=\"-1\"/><vehicle id=\"follower\" "
      "type=\"steady\" depart=\"0\" departPos=\"100\" departLane=\"0\" departSpeed=\"8.5\">"
      "<route edges=\"aj jb\"/></vehicle></routes>");
  testing::write_text(
      dir.file("s.toml"),
      "name = \"s\"\n[network]\nnodes = \"h.nod.xml\"\nedges = \"h.edg.xml\"\n"
      "[traffic]\nroutes = [\"follow.rou.xml\"]\n[ego]\nroute = [\"aj\", \"jb\"]\n");
  const Scenario s = convert_network(load_scenario(dir.file("s.toml")), dir.file("net"));
  World w(s, {});
  w.add_ego({"aj", "jb"}, 0);
  const LaneGeometry& in = *w.graph().lanes("aj")[0];
  const LaneGeometry& out = *w.graph().lanes("jb")[0];
  // The ego's rear axle: along aj_0 from 60 m before its end, then a quadratic Bezier curve
  // from aj_0's end to jb_0's start (its control point where the two lanes' lines cross),
  // then along jb_0; 8.5 m/s throughout.
  const Vec2 p0 = in.shape.back(), p2 = out.shape.front();
  const Vec2 a = in.shape[in.shape.size() - 2], b = out.shape[1];
  const double d1x = p0.x - a.x, d1y = p0.y - a.y, d2x = b.x - p2.x, d2y = b.y - p2.y;
  const double den = d1x * d2y - d1y * d2x;
  ASSERT_GT(std::abs(den), 1e-6);
  const double t = ((p2.x - p0.x) * d2y - (p2.y - p0.y) * d2x) / den;
  const Vec2 p1{p0.x + t * d1x, p0.y + t * d1y};
  std::vector<Vec2> path;
  const double n1 = std::hypot(d1x, d1y), n2 = std::hypot(d2x, d2y);
  for (double u = -60; u < 0; u += 0.05) path.push_back({p0.x + u * d1x / n1, p0.y + u * d1y / n1});
  for (int i = 0; i <= 400; ++i) {
    const double q = i / 400.0;
    path.push_back({(1 - q) * (1 - q) * p0.x + 2 * (1 - q) * q * p1.x + q * q * p2.x,
                    (1 - q) * (1 - q) * p0.y + 2 * (1 - q) * q * p1.y + q * q * p2.y});
  }
  for (double u = 0.05; u < 60; u += 0.05)
    path.push_back({p2.x + u * d2x / n2, p2.y + u * d2y / n2});
  std::vector<double> arc(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) {
    arc[i] = arc[i - 1] + std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  }
  const double v = 8.5, front = WorldOptions{}.ego_front_offset_m;
  double s_m = 0, min_gap = 1e9;
  int in_junction_steps = 0, on_other_lane_steps = 0;
  std::size_t k = 1;
  while (k + 1 < path.size()) {
    s_m += v * w.step_s();
    while (k + 1 < path.size() && arc[k] < s_m) ++k;
    const double heading = std::atan2(path[k].y - path[k - 1].y, path[k].x - path[k - 1].x);
    const Vec2 p = path[k];
    w.set_ego({p.x, p.y, heading, v});
    w.step();
    // Front bumper past aj_0's end, rear still short of jb: the ego is in the junction.
    const Vec2 f{p.x + front * std::cos(heading), p.y + front * std::sin(heading)};
    const Vec2 r{p.x - 0.9 * std::cos(heading), p.y - 0.9 * std::sin(heading)};
    const bool front_past = (f.x - p0.x) * d1x + (f.y - p0.y) * d1y > 0;
    const bool rear_short = (r.x - p2.x) * d2x + (r.y - p2.y) * d2y < 0;
    if (front_past && rear_short) {
      ++in_junction_steps;
      // SUMO has it on aj_0 or, once the rear is near jb_0, on jb_0; never on aj_1 or aj_2.
      const std::string lane = w.ego_lane_id();
      if (lane == "aj_1" || lane == "aj_2") ++on_other_lane_steps;
    }
    for (const VehicleState& o : w.vehicles()) {
      if (o.id != "follower") continue;
      // Centre to centre: 4.5 m is bumper to bumper for two 4.5 m cars in line.
      const double cx = p.x + (0.5 * 4.5 - 0.9) * std::cos(heading);
      const double cy = p.y + (0.5 * 4.5 - 0.9) * std::sin(heading);
      min_gap = std::min(min_gap, std::hypot(o.x - cx, o.y - cy) - 0.5 * (4.5 + o.length_m));
    }
  }
  ASSERT_GT(in_junction_steps, 10);
  EXPECT_EQ(on_other_lane_steps, 0);
  EXPECT_LT(min_gap, 15.0);  // it did follow the ego
  EXPECT_GT(min_gap, 0.5);   // and stayed behind it
}

}  // namespace
}  // namespace alvinn::drive
