// Networks users bring (issue 15): OpenStreetMap extracts the tests write themselves,
// imported with real netconvert and driven in real SUMO; lane permissions and the ego's
// vehicle class; traffic that the seed changes (and the same seed repeats); the ego seen by
// SUMO on a real lane in junctions; and each kind of bad network refused with one error that
// names the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "common/error.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/network_build.h"
#include "drive/world/network_summary.h"
#include "drive/world/route_planner.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"
#include "tests/drive/world/osm_fixtures.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

using testing::error_of;
using testing::ScratchDir;
using testing::write_text;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The OSM text written to DIR/NAME.osm, converted for driving (convert_network, as `alvinn
// drive --osm` does), with `vclass` as the scenario's ego.vclass.
Scenario osm_scenario(const ScratchDir& dir, const std::string& name, const std::string& osm,
                      int traffic = 0, const std::string& vclass = "") {
  write_text(dir.file(name + ".osm"), osm);
  Scenario s = scenario_for_net(dir.file(name + ".osm"), traffic, 1);
  s.ego_vclass = vclass;
  return convert_network(s, dir.file("net_" + s.name));
}

NetworkSummary summary_of(const std::string& net_file) {
  WorldOptions o;
  o.for_ego = false;
  const World w(scenario_for_net(net_file, 0, 1), o);
  return summarize_network(w.road_network());
}

const ClassLanes* class_lanes(const NetworkSummary& s, const std::string& vclass) {
  for (const auto& c : s.by_class)
    if (c.vclass == vclass) return &c;
  return nullptr;
}

TEST(OsmImport, TownHasJunctionsSignalsAndOneWayStreets) {
  ScratchDir dir("osm-town");
  write_text(dir.file("town.osm"), testing::osm_town());
  import_osm(dir.file("town.osm"), dir.file("town.net.xml"), dir.file("town.log"));
  const NetworkSummary s = summary_of(dir.file("town.net.xml"));
  // 4 streets and 4 avenues of 360 m, two of them one-way: 6 x 2 x 0.36 + 2 x 0.36 km.
  EXPECT_NEAR(s.road_km, 5.04, 0.6);
  EXPECT_GE(s.junctions, 12);
  EXPECT_GE(s.traffic_lights, 1);
  const ClassLanes* cars = class_lanes(s, "passenger");
  ASSERT_NE(cars, nullptr);
  EXPECT_GE(cars->lanes, s.edges);  // every street is open to cars
  std::printf("%s", describe_network(s).c_str());
}

TEST(OsmImport, MotorwayHasRampsAndFastLanes) {
  ScratchDir dir("osm-motorway");
  write_text(dir.file("m.osm"), testing::osm_motorway());
  import_osm(dir.file("m.osm"), dir.file("m.net.xml"), dir.file("m.log"));
  const NetworkSummary s = summary_of(dir.file("m.net.xml"));
  // 2 x 3 km of motorway, 2 x 3 km of local road, 4 ramps of ~0.4 km.
  EXPECT_GT(s.road_km, 11.0);
  EXPECT_LT(s.road_km, 15.0);
  EXPECT_GT(s.lane_km, s.road_km + 5.0);  // the motorway's two lanes
  ASSERT_NE(class_lanes(s, "passenger"), nullptr);
  const ClassLanes* bikes = class_lanes(s, "bicycle");
  // The type map keeps bicycles off the motorway and its ramps.
  if (bikes != nullptr) {
    EXPECT_LT(bikes->lanes, class_lanes(s, "passenger")->lanes);
  }
}

TEST(OsmImport, CircuitIsOpenToOneClassOnly) {
  ScratchDir dir("osm-circuit");
  write_text(dir.file("c.osm"), testing::osm_circuit());
  import_osm(dir.file("c.osm"), dir.file("c.net.xml"), dir.file("c.log"));
  const NetworkSummary s = summary_of(dir.file("c.net.xml"));
  EXPECT_EQ(s.lanes_open_to_all, 0);
  ASSERT_EQ(s.by_class.size(), 1u);
  EXPECT_EQ(s.by_class[0].vclass, "vip");
  EXPECT_NEAR(s.road_km, 2.05, 0.2);  // the ellipse's perimeter
}

TEST(OsmImport, TheConvertedNetworkIsNamedOnce) {
  // The bug of issue 15: osm.net.xml became .../osm.net.xml.net.xml.
  ScratchDir dir("osm-name");
  write_text(dir.file("o.osm"), testing::osm_circuit());
  import_osm(dir.file("o.osm"), dir.file("osm.net.xml"), dir.file("o.log"));
  const Scenario s = prepare_network_scenario(dir.file("osm.net.xml"), 0, 1, dir.file("work"));
  EXPECT_EQ(s.name, "osm");
  EXPECT_EQ(fs::path(s.net_file).filename(), "osm.net.xml");
}

TEST(EgoClass, PassengerByDefaultAndTheOnlyClassOnACircuit) {
  ScratchDir dir("ego-class");
  {
    const World w(osm_scenario(dir, "town", testing::osm_town()), WorldOptions{});
    EXPECT_EQ(w.ego_vclass(), "passenger");
  }
  {
    const World w(osm_scenario(dir, "circuit", testing::osm_circuit()), WorldOptions{});
    EXPECT_EQ(w.ego_vclass(), "vip");
    EXPECT_FALSE(w.graph().edge_ids().empty());
  }
}

TEST(EgoClass, AClassNoLaneAllowsIsOneErrorListingTheAllowedOnes) {
  ScratchDir dir("ego-class-refused");
  const Scenario s = osm_scenario(dir, "circuit", testing::osm_circuit(), 0, "passenger");
  const std::string msg = error_of([&] { World w(s, WorldOptions{}); });
  EXPECT_TRUE(contains(msg, dir.file("circuit.osm"))) << msg;
  EXPECT_TRUE(contains(msg, "'passenger'")) << msg;
  EXPECT_TRUE(contains(msg, "allow only: vip")) << msg;
  // And nothing of SUMO's own words for it.
  EXPECT_FALSE(contains(msg, "departlane")) << msg;
}

TEST(EgoClass, RoutesAndTheDepartureLaneKeepToLanesOpenToTheEgo) {
  // A road whose right lane is a bus lane: the ego (a car) departs on lane 1, which is
  // lane 0 of those open to it; SUMO refused lane 0 before ("Invalid departlane").
  ScratchDir dir("bus-lane");
  write_text(dir.file("b.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"b\" x=\"800\" y=\"0\"/></nodes>");
  write_text(dir.file("b.edg.xml"),
             "<edges><edge id=\"e\" from=\"a\" to=\"b\" numLanes=\"2\" speed=\"14\">"
             "<lane index=\"0\" allow=\"bus\"/></edge></edges>");
  write_text(dir.file("b.toml"),
             "name = \"b\"\n[network]\nnodes = \"b.nod.xml\"\nedges = \"b.edg.xml\"\n"
             "[episode]\nlength_m = 300\n");
  const Scenario s = convert_network(load_scenario(dir.file("b.toml")), dir.file("net"));
  Expert expert;
  EpisodeOptions opt;
  opt.length_m = 300;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_GE(r.metrics.distance_m, 300);
  EXPECT_EQ(r.metrics.interventions, 0);
  // The ego's path is the car lane (y ~ +1.6 m from the road's reference line), not the bus
  // lane.
  World w(s, WorldOptions{});
  ASSERT_EQ(w.graph().lanes("e").size(), 1u);
  EXPECT_EQ(w.graph().lanes("e")[0]->index, 1);
}

// The expert drives a few hundred metres of each extract, without a SUMO error.
class OsmDrive : public ::testing::TestWithParam<std::string> {};

TEST_P(OsmDrive, ExpertDrivesAFewHundredMetres) {
  ScratchDir dir("osm-drive-" + GetParam());
  const std::string osm = GetParam() == "town"       ? testing::osm_town()
                          : GetParam() == "motorway" ? testing::osm_motorway()
                                                     : testing::osm_circuit();
  const Scenario s = osm_scenario(dir, GetParam(), osm, 10);
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 3;
  opt.length_m = 300;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_GE(r.metrics.distance_m, 300) << r.end_reason;
  // In the town the expert does not yet yield at junctions (issue 15, item 3, another
  // change): there a collision may happen; SUMO must not fail.
  if (GetParam() != "town") {
    EXPECT_EQ(r.metrics.collisions, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Osm, OsmDrive, ::testing::Values("town", "motorway", "circuit"));

// Every traffic vehicle's type and pose for `steps` steps, as text.
std::string traffic_trace(const Scenario& s, std::uint64_t seed, int steps) {
  WorldOptions o;
  o.seed = seed;
  World w(s, o);
  const auto route = auto_route(w.graph(), 500);
  w.add_ego(route, 0);
  w.set_traffic(20);
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < steps; ++i) {
    w.step();
    for (const auto& v : w.vehicles())
      out << v.id << ' ' << v.type << ' ' << v.x << ' ' << v.y << ' ' << v.speed_mps << '\n';
  }
  return out.str();
}

TEST(Traffic, TheSeedChangesTrafficAndTheSameSeedRepeatsIt) {
  ScratchDir dir("traffic-seeds");
  const Scenario s = osm_scenario(dir, "town", testing::osm_town());
  const std::string a = traffic_trace(s, 1, 100);
  const std::string b = traffic_trace(s, 2, 100);
  const std::string a2 = traffic_trace(s, 1, 100);
  EXPECT_FALSE(a.empty());
  EXPECT_NE(a, b);
  EXPECT_EQ(a, a2);
  // Several vehicle types, not SUMO's one default.
  std::set<std::string> types;
  std::istringstream in(a);
  std::string id, type, rest;
  while (in >> id >> type && std::getline(in, rest)) types.insert(type);
  EXPECT_GE(types.size(), 2u);
  EXPECT_EQ(types.count("DEFAULT_VEHTYPE"), 0u);
}

TEST(EgoInSumo, OnARealLaneOfItsRouteInJunctionsToo) {
  // The ego is placed along its route's centre line across junctions (a network without
  // junction-internal lanes): SUMO must have it on a lane of its route every step, never
  // off the network ("") where traffic cannot see it.
  ScratchDir dir("ego-lane");
  const Scenario s = osm_scenario(dir, "town", testing::osm_town());
  World w(s, WorldOptions{});
  const auto route = auto_route(w.graph(), 800);
  ASSERT_GE(route.size(), 3u);
  const Path path = route_path(w.graph(), route, 0);
  w.add_ego(route, 0);
  w.step();
  const std::set<std::string> edges(route.begin(), route.end());
  int placed = 0;
  for (double s_m = 5; s_m < path.length_m() - 10; s_m += 1.0) {
    const Vec2 p = path.point_at(s_m);
    w.set_ego({p.x, p.y, path.heading_at(s_m), 10.0});
    w.step();
    const std::string lane = w.ego_lane_id();
    ASSERT_FALSE(lane.empty()) << "off the network at s = " << s_m << " m";
    EXPECT_EQ(edges.count(lane.substr(0, lane.rfind('_'))), 1u) << lane;
    ++placed;
  }
  EXPECT_GT(placed, 300);
}

TEST(BadNetwork, NotXmlIsOneErrorNamingTheFile) {
  ScratchDir dir("bad-not-xml");
  write_text(dir.file("junk.net.xml"), "this is not XML at all\n");
  const std::string msg =
      error_of([&] { prepare_network_scenario(dir.file("junk.net.xml"), 0, 1, dir.file("w")); });
  EXPECT_TRUE(contains(msg, dir.file("junk.net.xml"))) << msg;
  EXPECT_TRUE(contains(msg, "netconvert refused")) << msg;
  EXPECT_FALSE(fs::exists(dir.file("w/net_junk/junk.net.xml")));
}

TEST(BadNetwork, AnEmptyFileIsOneErrorNamingTheFile) {
  ScratchDir dir("bad-empty");
  write_text(dir.file("empty.net.xml"), "");
  write_text(dir.file("empty.osm"), "");
  for (const char* f : {"empty.net.xml", "empty.osm"}) {
    const std::string msg =
        error_of([&] { prepare_network_scenario(dir.file(f), 0, 1, dir.file("w")); });
    EXPECT_TRUE(contains(msg, dir.file(f))) << msg;
    EXPECT_TRUE(contains(msg, "is empty")) << msg;
  }
}

TEST(BadNetwork, AnOsmFileNetconvertRejectsIsOneErrorNamingIt) {
  ScratchDir dir("bad-osm");
  // Well-formed XML without a single road.
  write_text(dir.file("noroads.osm"),
             "<?xml version=\"1.0\"?>\n<osm version=\"0.6\"><node id=\"1\" lat=\"50\" "
             "lon=\"8\"/></osm>\n");
  write_text(dir.file("broken.osm"), "<osm version=\"0.6\"><node id=\"1\" lat=\"50\"");
  for (const char* f : {"noroads.osm", "broken.osm"}) {
    const std::string msg =
        error_of([&] { import_osm(dir.file(f), dir.file("out.net.xml"), dir.file("log")); });
    EXPECT_TRUE(contains(msg, dir.file(f))) << msg;
    EXPECT_TRUE(contains(msg, "netconvert refused the OpenStreetMap file")) << msg;
    EXPECT_FALSE(fs::exists(dir.file("out.net.xml")));
  }
}

TEST(BadNetwork, NoLaneForTheEgosClassNamesTheFileAndTheClasses) {
  ScratchDir dir("bad-class");
  const Scenario s = osm_scenario(dir, "town", testing::osm_town(), 0, "tram");
  const std::string msg = error_of([&] { World w(s, WorldOptions{}); });
  EXPECT_TRUE(contains(msg, dir.file("town.osm"))) << msg;
  EXPECT_TRUE(contains(msg, "'tram'")) << msg;
}

TEST(Scenario, EgoVclassAndOsmKeysReadBackAndUnknownClassesAreRefused) {
  ScratchDir dir("osm-keys");
  write_text(dir.file("c.osm"), testing::osm_circuit());
  write_text(dir.file("c.toml"),
             "name = \"c\"\n[network]\nosm = \"c.osm\"\n[ego]\nvclass = \"vip\"\n");
  const Scenario s = load_scenario(dir.file("c.toml"));
  EXPECT_EQ(s.osm_file, dir.file("c.osm"));
  EXPECT_EQ(s.ego_vclass, "vip");
  const Scenario back = parse_scenario(scenario_to_toml(s), s.source_file, dir.path().string());
  EXPECT_EQ(back.osm_file, s.osm_file);
  EXPECT_EQ(back.ego_vclass, "vip");
  write_text(dir.file("bad.toml"),
             "name = \"c\"\n[network]\nosm = \"c.osm\"\n[ego]\nvclass = \"spaceship\"\n");
  const std::string msg = error_of([&] { load_scenario(dir.file("bad.toml")); });
  EXPECT_TRUE(contains(msg, "bad.toml")) << msg;
  EXPECT_TRUE(contains(msg, "'spaceship' is not a SUMO vehicle class")) << msg;
}

}  // namespace
}  // namespace alvinn::drive
