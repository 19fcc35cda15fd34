// The scripted speed controller and the expert on real SUMO networks built by netconvert: a
// tight turn tracked at its planned speed with braking ahead of it, a red light stopped at
// and left on green, and a minor road that gives way to a stream of priority traffic.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "drive/drivers/expert.h"
#include "drive/drivers/speed_planner.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/network_build.h"
#include "drive/world/subprocess.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
using testing::write_text;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

// A scenario file in `dir` on nodes/edges XML (or a prepared .net.xml), converted.
Scenario scenario_on(const ScratchDir& dir, const std::string& network_lines,
                     const std::string& extra) {
  write_text(dir.file("s.toml"), "name = \"s\"\n[network]\n" + network_lines +
                                     "\n[ego]\ntarget_speed_mps = 13\n" + extra);
  return convert_network(load_scenario(dir.file("s.toml")), dir.file("net"));
}

EpisodeResult drive_expert(const Scenario& s, double length_m) {
  EpisodeOptions opt;
  opt.seed = 3;
  opt.length_m = length_m;
  opt.keep_trajectory = true;
  Expert expert;
  return run_episode(s, expert, opt);
}

// A 150 m straight, a 90 degree left turn of 8 m radius, 60 m straight on: one edge whose
// shape netconvert keeps as the lane centre (spreadType center).
TEST(PlannerOnSumo, TightTurnIsTrackedAtItsPlannedSpeedAfterBrakingAhead) {
  ScratchDir dir("planner-turn");
  const double r = 8, x0 = 150;
  std::string shape = "0,0 ";
  for (int i = 0; i <= 24; ++i) {
    const double a = (M_PI / 2) * i / 24;
    shape += num(x0 + r * std::sin(a)) + "," + num(r - r * std::cos(a)) + " ";
  }
  shape += num(x0 + r) + ",68";
  write_text(dir.file("t.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"c\" x=\"158\" y=\"68\"/></nodes>");
  write_text(dir.file("t.edg.xml"),
             "<edges><edge id=\"turn\" from=\"a\" to=\"c\" numLanes=\"1\" speed=\"13.9\" spreadType=\"center\" shape=\"" +
                 shape + "\"/></edges>");
  const Scenario s = scenario_on(dir, "nodes = \"t.nod.xml\"\nedges = \"t.edg.xml\"",
                                 "route = [\"turn\"]\n[episode]\nlength_m = 200\n");
  const EpisodeResult res = drive_expert(s, 200);
  ASSERT_FALSE(res.trajectory.empty());
  const double v_curve = curve_speed_mps(1 / r, s.planner.lateral_accel_mps2);
  const double centre_m = VehicleParams{}.centre_offset_m();
  double max_offset = 0, max_v_before = 0, brake_x = -1, v_entry = -1, min_v_in_turn = 99;
  double max_lat_accel = 0, last_v = 0;
  bool through = false;
  for (const TrajectoryPoint& p : res.trajectory) {
    max_offset = std::max(max_offset, std::abs(p.lateral_offset_m));
    const double h = p.heading_rad, centre_x = p.x_m + centre_m * std::cos(h);
    if (p.x_m < x0 - 40) max_v_before = std::max(max_v_before, p.speed_mps);
    if (brake_x < 0 && p.speed_mps < last_v - 0.05 && p.x_m < x0) brake_x = p.x_m;
    if (v_entry < 0 && centre_x >= x0) v_entry = p.speed_mps;
    if (h > 0.17 && h < 1.4) min_v_in_turn = std::min(min_v_in_turn, p.speed_mps);
    max_lat_accel = std::max(max_lat_accel, p.speed_mps * p.speed_mps * std::abs(p.curvature_per_m));
    if (p.y_m > r + 10) through = true;
    last_v = p.speed_mps;
  }
  EXPECT_TRUE(through);
  EXPECT_EQ(res.metrics.interventions, 0);
  EXPECT_LT(max_offset, 0.5);     // tracked within half a metre
  EXPECT_GT(max_v_before, 12.0);  // it was going fast ...
  // ... and began braking ahead of the turn, about where comfortable braking must begin.
  const double brake_m = (max_v_before * max_v_before - v_curve * v_curve) / (2 * 2.0);
  EXPECT_GT(brake_x, x0 - 4 - centre_m - brake_m - 15);
  EXPECT_LT(brake_x, x0 - brake_m + 6);
  EXPECT_LE(v_entry, v_curve + 0.2);  // at the planned speed where the turn begins
  EXPECT_GE(min_v_in_turn, v_curve - 0.8);
  EXPECT_LE(max_lat_accel, 1.15 * s.planner.lateral_accel_mps2);
}

// A straight road through a signal at x = 200 that is red for the first 25 s, then green.
TEST(PlannerOnSumo, StopsAtARedLightAndGoesOnGreen) {
  ScratchDir dir("planner-red");
  write_text(dir.file("r.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"b\" x=\"200\" y=\"0\" "
             "type=\"traffic_light\"/><node id=\"c\" x=\"400\" y=\"0\"/></nodes>");
  write_text(dir.file("r.edg.xml"),
             "<edges><edge id=\"ab\" from=\"a\" to=\"b\" numLanes=\"1\" speed=\"13.9\"/>"
             "<edge id=\"bc\" from=\"b\" to=\"c\" numLanes=\"1\" speed=\"13.9\"/></edges>");
  write_text(dir.file("r.tll.xml"),
             "<tlLogics><tlLogic id=\"b\" type=\"static\" programID=\"0\" offset=\"0\">"
             "<phase duration=\"25\" state=\"r\"/><phase duration=\"100\" state=\"G\"/>"
             "</tlLogic></tlLogics>");
  ASSERT_EQ(run_command({"netconvert", "-n", dir.file("r.nod.xml"), "-e", dir.file("r.edg.xml"),
                         "--tllogic-files", dir.file("r.tll.xml"), "-o", dir.file("r.net.xml")},
                        dir.file("netconvert.log")),
            0);
  const Scenario s = scenario_on(dir, "net = \"r.net.xml\"", "route = [\"ab\", \"bc\"]\n");
  const EpisodeResult res = drive_expert(s, 320);
  ASSERT_FALSE(res.trajectory.empty());
  // The stop line: where lane ab ends (the junction's edge, a few metres before x = 200).
  const double front_m = VehicleParams{}.front_offset_m();
  double max_front_red = 0, min_v_red = 99, t_cross = -1;
  for (const TrajectoryPoint& p : res.trajectory) {
    const double front = p.x_m + front_m * std::cos(p.heading_rad);
    if (p.time_s < 24.5) {
      max_front_red = std::max(max_front_red, front);
      if (front > 150) min_v_red = std::min(min_v_red, p.speed_mps);
    }
    if (t_cross < 0 && front > 200) t_cross = p.time_s;
  }
  EXPECT_LT(max_front_red, 200 - 0.5);  // never past the stop line while red
  EXPECT_GT(max_front_red, 180);        // ... but waiting near it
  EXPECT_LT(min_v_red, 0.1);            // standing
  EXPECT_GT(t_cross, 25.0);             // across after it turned green ...
  EXPECT_LT(t_cross, 40.0);             // ... and soon after
  EXPECT_EQ(res.metrics.interventions, 0);
}

// A priority road west-east with a stream of traffic for 30 s; the ego comes from the south
// on a minor road and must wait at the junction until the stream has passed.
TEST(PlannerOnSumo, YieldsToPriorityTrafficAtAnUnsignalledJunction) {
  ScratchDir dir("planner-yield");
  write_text(dir.file("y.nod.xml"),
             "<nodes><node id=\"w\" x=\"0\" y=\"200\"/><node id=\"j\" x=\"200\" y=\"200\" "
             "type=\"priority\"/><node id=\"e\" x=\"400\" y=\"200\"/>"
             "<node id=\"s\" x=\"200\" y=\"0\"/><node id=\"n\" x=\"200\" y=\"400\"/></nodes>");
  write_text(dir.file("y.edg.xml"),
             "<edges>"
             "<edge id=\"wj\" from=\"w\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
             "<edge id=\"je\" from=\"j\" to=\"e\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
             "<edge id=\"sj\" from=\"s\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
             "<edge id=\"jn\" from=\"j\" to=\"n\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
             "</edges>");
  write_text(dir.file("flow.rou.xml"),
             "<routes><flow id=\"f\" begin=\"0\" end=\"30\" period=\"2.5\" from=\"wj\" to=\"je\" "
             "departSpeed=\"max\" departLane=\"best\"/></routes>");
  const Scenario s = scenario_on(
      dir, "nodes = \"y.nod.xml\"\nedges = \"y.edg.xml\"\n[traffic]\nroutes = [\"flow.rou.xml\"]",
      "route = [\"sj\", \"jn\"]\n");
  const EpisodeResult res = drive_expert(s, 300);
  ASSERT_FALSE(res.trajectory.empty());
  const double front_m = VehicleParams{}.front_offset_m();
  double max_front_wait = -1e9, min_v = 99, t_cross = -1;
  for (const TrajectoryPoint& p : res.trajectory) {
    // The junction is at y = 200 (netconvert keeps coordinates that start at 0).
    const double front = p.y_m + front_m * std::sin(p.heading_rad) - 200;
    if (front > -40 && front < 0) min_v = std::min(min_v, p.speed_mps);
    if (p.time_s < 38) max_front_wait = std::max(max_front_wait, front);
    if (t_cross < 0 && front > 0) t_cross = p.time_s;
  }
  EXPECT_LT(min_v, 0.1);           // it stopped before the junction ...
  EXPECT_LT(max_front_wait, 0.0);  // ... while the stream went by
  EXPECT_GT(t_cross, 38.0);        // the last vehicle of the stream reaches it at ~42 s
  EXPECT_GT(t_cross, 0.0);         // and then crossed
  EXPECT_EQ(res.metrics.collisions, 0);
  EXPECT_EQ(res.metrics.interventions, 0);
}

// Stop signs: at a priority_stop junction the minor road's link is 's', at an allway_stop
// every link is 'w'. With no traffic at all the ego still comes to a full stop at the line,
// then drives on (before, both were taken as give-way lines and driven through at speed).
TEST(PlannerOnSumo, StopsFullyAtAStopSignThenGoesOn) {
  for (const std::string type : {"priority_stop", "allway_stop"}) {
    SCOPED_TRACE(type);
    ScratchDir dir("planner-stop-" + type);
    write_text(dir.file("y.nod.xml"),
               "<nodes><node id=\"w\" x=\"0\" y=\"200\"/><node id=\"j\" x=\"200\" "
               "y=\"200\" type=\"" +
                   type +
                   "\"/><node id=\"e\" x=\"400\" y=\"200\"/>"
                   "<node id=\"s\" x=\"200\" y=\"0\"/><node id=\"n\" x=\"200\" "
                   "y=\"400\"/></nodes>");
    write_text(dir.file("y.edg.xml"),
               "<edges>"
               "<edge id=\"wj\" from=\"w\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
               "<edge id=\"je\" from=\"j\" to=\"e\" numLanes=\"1\" speed=\"13.9\" priority=\"3\"/>"
               "<edge id=\"sj\" from=\"s\" to=\"j\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
               "<edge id=\"jn\" from=\"j\" to=\"n\" numLanes=\"1\" speed=\"13.9\" priority=\"1\"/>"
               "</edges>");
    const Scenario s = scenario_on(dir, "nodes = \"y.nod.xml\"\nedges = \"y.edg.xml\"",
                                   "route = [\"sj\", \"jn\"]\n");
    const EpisodeResult res = drive_expert(s, 300);
    ASSERT_FALSE(res.trajectory.empty());
    const double front_m = VehicleParams{}.front_offset_m();
    double min_v = 99, front_at_min = -1e9, max_v_after = 0;
    for (const TrajectoryPoint& p : res.trajectory) {
      const double front = p.y_m + front_m * std::sin(p.heading_rad) - 200;
      if (front > -30 && front < 0 && p.speed_mps < min_v) {
        min_v = p.speed_mps;
        front_at_min = front;
      }
      if (front > 30) max_v_after = std::max(max_v_after, p.speed_mps);
    }
    EXPECT_LT(min_v, 0.1);              // a full stop ...
    EXPECT_GT(front_at_min, -15.0);     // ... at the line (the junction's edge is ~6 m out)
    EXPECT_GT(max_v_after, 8.0);        // and then on
    EXPECT_EQ(res.metrics.collisions, 0);
    EXPECT_EQ(res.end_reason, "distance");
  }
}

// A 2-lane road whose left turn leaves only from the left lane; the ego starts on the right
// lane, so its path changes lanes before the junction, while a stream of cars drives by on
// the left lane, ~19 m apart at 13.9 m/s: no gap is safe (MOBIL's criterion), so the ego
// must wait before its lane change until the stream has passed, then change and turn.
TEST(PlannerOnSumo, WaitsForAGapBeforeChangingIntoABusyLane) {
  ScratchDir dir("planner-gap");
  write_text(dir.file("g.nod.xml"),
             "<nodes><node id=\"w\" x=\"0\" y=\"0\"/><node id=\"j\" x=\"300\" y=\"0\" "
             "type=\"priority\"/><node id=\"e\" x=\"500\" y=\"0\"/>"
             "<node id=\"n\" x=\"300\" y=\"200\"/></nodes>");
  write_text(dir.file("g.edg.xml"),
             "<edges>"
             "<edge id=\"a\" from=\"w\" to=\"j\" numLanes=\"2\" speed=\"13.9\"/>"
             "<edge id=\"b\" from=\"j\" to=\"e\" numLanes=\"2\" speed=\"13.9\"/>"
             "<edge id=\"c\" from=\"j\" to=\"n\" numLanes=\"1\" speed=\"13.9\"/>"
             "</edges>");
  write_text(dir.file("flow.rou.xml"),
             "<routes><vType id=\"steady\" sigma=\"0\" speedFactor=\"1\" speedDev=\"0\" "
             "laneChangeModel=\"LC2013\" lcStrategic=\"0\" lcSpeedGain=\"0\" "
             "lcKeepRight=\"0\"/><flow id=\"f\" type=\"steady\" begin=\"0\" end=\"30\" "
             "period=\"1.4\" from=\"a\" to=\"b\" departSpeed=\"max\" departLane=\"1\" "
             "arrivalLane=\"1\"/></routes>");
  const Scenario s = scenario_on(
      dir, "nodes = \"g.nod.xml\"\nedges = \"g.edg.xml\"\n[traffic]\nroutes = [\"flow.rou.xml\"]",
      "route = [\"a\", \"c\"]\nlane = 0\n");
  const EpisodeResult res = drive_expert(s, 420);
  ASSERT_FALSE(res.trajectory.empty());
  // The lanes' centres are at y = -4.8 (right) and -1.6 (left): the change begins where the
  // ego leaves the right lane's centre by half a metre.
  double t_change = -1, min_v_before = 99;
  for (const TrajectoryPoint& p : res.trajectory) {
    if (p.x_m > 300) break;
    if (t_change < 0 && p.y_m > -4.3 && p.time_s > 1) t_change = p.time_s;
    if (t_change < 0 && p.x_m > 150) min_v_before = std::min(min_v_before, p.speed_mps);
  }
  for (const std::string& line : res.infractions) ADD_FAILURE() << line;
  EXPECT_EQ(res.metrics.collisions, 0);
  EXPECT_EQ(res.metrics.interventions, 0);
  EXPECT_LT(min_v_before, 1.0);   // it waited before the change ...
  EXPECT_GT(t_change, 40.0);      // ... until the stream (the last car departs at 30 s) passed
  EXPECT_EQ(res.end_reason, "distance");
}

// A right-angle corner of two 2-lane roads (a netgenerate grid's corner): both lanes turn
// right, lane by lane, and the ego turns from the left lane on a wider arc that sweeps across
// the right lane's path. Cars on the right lane come up every 3 s at 15 m/s and, as SUMO's
// cars do at a junction without internal lanes, take the corner without slowing. The ego
// lets them go first (before, one hit it in the turn: 'f.2' right at 15.0 m/s).
TEST(PlannerOnSumo, LetsCarsOnTheInsideOfItsTurnGoFirst) {
  ScratchDir dir("planner-side");
  write_text(dir.file("c.nod.xml"),
             "<nodes><node id=\"w\" x=\"0\" y=\"0\"/><node id=\"j\" x=\"250\" y=\"0\" "
             "type=\"priority\"/><node id=\"s\" x=\"250\" y=\"-250\"/></nodes>");
  write_text(dir.file("c.edg.xml"),
             "<edges><edge id=\"a\" from=\"w\" to=\"j\" numLanes=\"2\" speed=\"15\"/>"
             "<edge id=\"b\" from=\"j\" to=\"s\" numLanes=\"2\" speed=\"15\"/></edges>");
  write_text(dir.file("flow.rou.xml"),
             "<routes><vType id=\"steady\" sigma=\"0\" speedFactor=\"1\" speedDev=\"0\" "
             "lcStrategic=\"0\" lcSpeedGain=\"0\" lcKeepRight=\"0\"/><flow id=\"f\" "
             "type=\"steady\" begin=\"0\" end=\"60\" period=\"3\" from=\"a\" to=\"b\" "
             "departSpeed=\"max\" departLane=\"0\" arrivalLane=\"0\"/></routes>");
  const Scenario s = scenario_on(
      dir, "nodes = \"c.nod.xml\"\nedges = \"c.edg.xml\"\n[traffic]\nroutes = [\"flow.rou.xml\"]",
      "route = [\"a\", \"b\"]\nlane = 1\n");
  const EpisodeResult res = drive_expert(s, 400);
  for (const std::string& line : res.infractions) ADD_FAILURE() << line;
  EXPECT_EQ(res.metrics.collisions, 0);
  EXPECT_EQ(res.metrics.interventions, 0);
  EXPECT_EQ(res.end_reason, "distance");
}


// A stream of priority traffic turns right from the south into lane 0 of the ego's next
// road (je) and changes to lane 1 there at once (its route ends on lane 1); the ego comes
// from the north on a minor road and turns left into lane 1. SUMO makes the two links no
// foes (different lanes), but its cars change lanes on the new edge without seeing the ego,
// which it still holds on its own lane: the ego waits for the stream as for a foe. (Before,
// the ego went at 12 s into the stream's path; on spider:20:signals=0 a car that turned
// into the other lane changed into the ego at 106.5 s.)
TEST(PlannerOnSumo, WaitsForPriorityCarsTurningIntoTheOtherLaneOfItsRoad) {
  ScratchDir dir("planner-merge");
  write_text(dir.file("m.nod.xml"),
             "<nodes><node id=\"n\" x=\"200\" y=\"400\"/><node id=\"j\" x=\"200\" y=\"200\" "
             "type=\"priority\"/><node id=\"s\" x=\"200\" y=\"0\"/><node id=\"e\" x=\"400\" "
             "y=\"200\"/><node id=\"w\" x=\"0\" y=\"200\"/></nodes>");
  std::string edges = "<edges>";
  for (const char* e : {"wj w j 1 3", "je j e 2 3", "ej e j 2 3", "jw j w 2 3", "nj n j 1 1",
                        "jn j n 1 1", "sj s j 2 1", "js j s 1 1"}) {
    const std::string d(e);
    edges += "<edge id=\"" + d.substr(0, 2) + "\" from=\"" + d.substr(3, 1) + "\" to=\"" +
             d.substr(5, 1) + "\" numLanes=\"" + d.substr(7, 1) + "\" speed=\"13.9\" priority=\"" +
             d.substr(9, 1) + "\"/>";
  }
  write_text(dir.file("m.edg.xml"), edges + "</edges>");
  // The south road's right lane turns right only (into je_0), its left lane goes straight.
  write_text(dir.file("m.con.xml"),
             "<connections><connection from=\"sj\" to=\"je\" fromLane=\"0\" toLane=\"0\"/>"
             "<connection from=\"sj\" to=\"jn\" fromLane=\"1\" toLane=\"0\"/></connections>");
  ASSERT_EQ(run_command({"netconvert", "-n", dir.file("m.nod.xml"), "-e", dir.file("m.edg.xml"),
                         "-x", dir.file("m.con.xml"), "--no-internal-links", "true",
                         "--no-turnarounds", "true", "-o", dir.file("m.net.xml")},
                        dir.file("netconvert.log")),
            0);
  write_text(dir.file("flow.rou.xml"),
             "<routes><vType id=\"steady\" sigma=\"0\" speedFactor=\"1\" speedDev=\"0\"/>"
             "<flow id=\"f\" type=\"steady\" begin=\"0\" end=\"60\" period=\"4\" from=\"sj\" "
             "to=\"je\" departSpeed=\"max\" departLane=\"0\" arrivalLane=\"1\"/></routes>");
  const Scenario s = scenario_on(dir, "net = \"m.net.xml\"\n[traffic]\nroutes = [\"flow.rou.xml\"]",
                                 "route = [\"nj\", \"je\"]\n");
  const EpisodeResult res = drive_expert(s, 350);
  ASSERT_FALSE(res.trajectory.empty());
  const double front_m = VehicleParams{}.front_offset_m();
  double t_cross = -1;
  for (const TrajectoryPoint& p : res.trajectory) {
    // Southbound: the front is past the junction's centre below y = 200.
    const double front_y = p.y_m + front_m * std::sin(p.heading_rad);
    if (t_cross < 0 && front_y < 200) t_cross = p.time_s;
  }
  // The stream's last car leaves at ~56 s and turns at ~70 s.
  EXPECT_GT(t_cross, 60.0);
  EXPECT_EQ(res.metrics.collisions, 0);
  EXPECT_EQ(res.metrics.interventions, 0);
  EXPECT_EQ(res.end_reason, "distance");
}


// A light turns amber when the ego is 11 m before it at 8 m/s, about to turn right slowly
// (4.2 m/s): too near to stop comfortably, too slow to be across before red; the cross
// street's car waiting at its red goes at its green 3 s later and, without internal lanes,
// jumps across the junction. The ego brakes harder (3.2 m/s^2) and waits for the next green.
// (Main's binary went on and was hit at 26.8 s, 'cross' at 2.3 m/s, -39 deg: grid:20 with
// signals at 180.8 s.)
TEST(PlannerOnSumo, StopsOnAmberWhenItCouldNotBeAcrossBeforeRed) {
  ScratchDir dir("planner-amber");
  write_text(dir.file("a.nod.xml"),
             "<nodes><node id=\"s\" x=\"0\" y=\"-300\"/><node id=\"j\" x=\"0\" y=\"0\" "
             "type=\"traffic_light\"/><node id=\"e\" x=\"300\" y=\"0\"/><node id=\"w\" "
             "x=\"-300\" y=\"0\"/><node id=\"n\" x=\"0\" y=\"300\"/></nodes>");
  write_text(dir.file("a.edg.xml"),
             "<edges><edge id=\"sj\" from=\"s\" to=\"j\" numLanes=\"1\" speed=\"13.9\"/>"
             "<edge id=\"wj\" from=\"w\" to=\"j\" numLanes=\"1\" speed=\"13.9\"/>"
             "<edge id=\"je\" from=\"j\" to=\"e\" numLanes=\"1\" speed=\"13.9\"/>"
             "<edge id=\"jn\" from=\"j\" to=\"n\" numLanes=\"1\" speed=\"13.9\"/></edges>");
  // Links 0, 1: from sj (the ego's right turn is 0); 2, 3: from wj. Amber at 23-26 s.
  write_text(dir.file("a.tll.xml"),
             "<tlLogics><tlLogic id=\"j\" type=\"static\" programID=\"0\" offset=\"0\">"
             "<phase duration=\"23\" state=\"GGrr\"/><phase duration=\"3\" state=\"yyrr\"/>"
             "<phase duration=\"15\" state=\"rrGG\"/><phase duration=\"3\" state=\"rryy\"/>"
             "<phase duration=\"200\" state=\"GGrr\"/></tlLogic></tlLogics>");
  ASSERT_EQ(run_command({"netconvert", "-n", dir.file("a.nod.xml"), "-e", dir.file("a.edg.xml"),
                         "--tllogic-files", dir.file("a.tll.xml"), "--no-internal-links", "true",
                         "--no-turnarounds", "true", "-o", dir.file("a.net.xml")},
                        dir.file("netconvert.log")),
            0);
  write_text(dir.file("cross.rou.xml"),
             "<routes><vType id=\"steady\" sigma=\"0\" speedFactor=\"1\" speedDev=\"0\"/>"
             "<vehicle id=\"cross\" type=\"steady\" depart=\"0\" departPos=\"200\" "
             "departSpeed=\"0\"><route edges=\"wj je\"/></vehicle></routes>");
  const Scenario s = scenario_on(dir, "net = \"a.net.xml\"\n[traffic]\nroutes = [\"cross.rou.xml\"]",
                                 "route = [\"sj\", \"je\"]\n");
  const EpisodeResult res = drive_expert(s, 400);
  ASSERT_FALSE(res.trajectory.empty());
  // The stop line is where sj ends, y = 292.8 (netconvert moves the network to start at 0).
  const double front_m = VehicleParams{}.front_offset_m();
  double t_cross = -1, min_v = 99;
  for (const TrajectoryPoint& p : res.trajectory) {
    const double front_y = p.y_m + front_m * std::sin(p.heading_rad);
    if (front_y > 280 && front_y < 292.8) min_v = std::min(min_v, p.speed_mps);
    if (t_cross < 0 && front_y > 292.8) t_cross = p.time_s;
  }
  for (const std::string& line : res.infractions) ADD_FAILURE() << line;
  EXPECT_LT(min_v, 0.1);      // it stopped at the line
  EXPECT_GT(t_cross, 44.0);   // and went at the next green
  EXPECT_EQ(res.metrics.collisions, 0);
  EXPECT_EQ(res.metrics.red_lights, 0);
  EXPECT_EQ(res.end_reason, "distance");
}

}  // namespace
}  // namespace alvinn::drive
