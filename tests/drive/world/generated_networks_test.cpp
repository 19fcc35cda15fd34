// The built-in town and the generated families (real netgenerate and netconvert, real SUMO):
// names, signals, lanes, caching, bad names, and the expert driving them.
#include "drive/world/generated_networks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "common/error.h"
#include "drive/camera/scene_builder.h"
#include "drive/drivers/expert.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/route_planner.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

using testing::error_of;
using testing::ScratchDir;

TEST(GeneratedName, ParsesFamilySeedLanesAndSignals) {
  GeneratedSpec g;
  EXPECT_FALSE(parse_generated_name("oval", g));
  EXPECT_FALSE(parse_generated_name("oval:lane=1", g));
  EXPECT_FALSE(parse_generated_name("my/grid:3.toml", g));
  ASSERT_TRUE(parse_generated_name("grid:7", g));
  EXPECT_EQ(g.family, "grid");
  EXPECT_EQ(g.seed, 7u);
  EXPECT_EQ(g.lanes, 2);
  EXPECT_TRUE(g.signals);
  EXPECT_EQ(generated_scenario_name(g), "grid-7");
  ASSERT_TRUE(parse_generated_name("spider:12:lanes=3:signals=0", g));
  EXPECT_EQ(g.family, "spider");
  EXPECT_EQ(g.lanes, 3);
  EXPECT_FALSE(g.signals);
  EXPECT_EQ(generated_scenario_name(g), "spider-12-lanes3-nosignals");
  for (const char* bad : {"grid:", "grid:x", "grid:-1", "random:3:lanes=9", "random:3:lanes=0",
                          "spider:3:signals=2", "grid:3:colour=red"}) {
    const std::string msg = error_of([&] { parse_generated_name(bad, g); });
    EXPECT_NE(msg.find(bad), std::string::npos) << bad << ": " << msg;
    EXPECT_NE(msg.find("SEED"), std::string::npos) << msg;
  }
}

TEST(GeneratedNetwork, SignalsOnSomeJunctionsLanesAsAskedAndReused) {
  ScratchDir dir("gen-net");
  GeneratedSpec spec;
  ASSERT_TRUE(parse_generated_name("grid:4:lanes=3", spec));
  const std::string net = generate_family_network(spec, dir.file("g"), "grid:4");
  const std::string text = testing::read_text(net);
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::size_t lights = count("type=\"traffic_light\"");
  const std::size_t priority = count("type=\"priority\"");
  EXPECT_GE(lights, 1u);
  EXPECT_GE(priority, 1u);                   // some, not all
  EXPECT_GT(count("_2\" index=\"2\""), 0u);  // third lanes
  // Made once per folder: a second call reuses the file.
  const auto written = fs::last_write_time(net);
  EXPECT_EQ(generate_family_network(spec, dir.file("g"), "grid:4"), net);
  EXPECT_EQ(fs::last_write_time(net), written);
  // Without signals, none; another seed, another network.
  GeneratedSpec plain = spec;
  plain.signals = false;
  EXPECT_EQ(testing::read_text(generate_family_network(plain, dir.file("p"), "x"))
                .find("type=\"traffic_light\""),
            std::string::npos);
  GeneratedSpec other = spec;
  other.seed = 5;
  EXPECT_NE(testing::read_text(generate_family_network(other, dir.file("o"), "x")), text);
}

TEST(GeneratedScenario, PreparedByNameWithTheEgoLaneSuffix) {
  ScratchDir dir("gen-prepare");
  const Scenario s = prepare_scenario("random:2:lanes=1:lane=0", dir.path().string());
  EXPECT_EQ(s.name, "random-2-lanes1-lane0");
  EXPECT_TRUE(fs::is_regular_file(s.net_file));
  EXPECT_EQ(s.source_file, "random:2");
  EXPECT_GT(s.traffic_vehicles, 0);
  const std::string msg = error_of([&] { prepare_scenario("grid:abc", dir.path().string()); });
  EXPECT_NE(msg.find("grid:abc"), std::string::npos) << msg;
  // An unknown name lists the families too.
  EXPECT_NE(error_of([&] { prepare_scenario("nosuch", dir.path().string()); }).find("grid:SEED"),
            std::string::npos);
}

TEST(BuiltinTown, HasSignalsTwoLaneAvenuesAndIsListed) {
  bool listed = false;
  for (const auto& b : builtin_scenarios()) listed = listed || b.name == "town";
  EXPECT_TRUE(listed);
  ScratchDir dir("gen-town");
  const Scenario s = prepare_scenario("town", dir.path().string());
  const std::string text = testing::read_text(s.net_file);
  EXPECT_NE(text.find("type=\"traffic_light\""), std::string::npos);
  World w(s, {});
  EXPECT_EQ(w.graph().lanes("j01_j11").size(), 2u);  // the east-west avenue
  EXPECT_EQ(w.graph().lanes("j00_j10").size(), 1u);  // a side street
  int signalled = 0;
  for (const auto& l : w.road_network().lanes)
    for (const auto& k : l.links) signalled += k.signalled;
  EXPECT_GT(signalled, 0);
}

// Stop lines are painted where the town's lanes end at lights and give-way lines where they
// yield; the hand-built tracks (whose pictures the published results depend on) get none.
class StopLines : public ::testing::TestWithParam<std::string> {};

TEST_P(StopLines, OnlyWhereLanesMeetLightsOrYield) {
  ScratchDir dir("gen-stoplines");
  const Scenario s = prepare_scenario(GetParam(), dir.path().string());
  World w(s, {});
  const SceneOptions o;
  const render::Scene scene = SceneBuilder(o).build_static(w.road_network());
  int stop = 0, give_way = 0;
  for (const auto& m : scene.markings) {
    if (m.width_m != o.stop_line_width_m) continue;
    (m.kind == render::MarkingKind::kSolid ? stop : give_way) += 1;
    ASSERT_EQ(m.line.size(), 2u);
    const double len = std::hypot(m.line[1].x - m.line[0].x, m.line[1].y - m.line[0].y);
    EXPECT_GT(len, 2.0);  // across the lane
    EXPECT_LT(len, 4.0);
  }
  if (GetParam() == "town") {
    EXPECT_GE(stop, 8);
    EXPECT_GE(give_way, 8);
  } else {
    EXPECT_EQ(stop + give_way, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Scene, StopLines,
                         ::testing::Values("town", "oval", "country", "boulevard"));

// The expert on the town and on each family: the scenario loads, SUMO runs it, the planned
// route takes the car some hundred metres through junctions.
class JunctionScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(JunctionScenario, ExpertDrivesSomeHundredMetres) {
  ScratchDir dir("gen-drive");
  const Scenario s = prepare_scenario(GetParam(), dir.path().string());
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 3;
  opt.length_m = 400;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_GE(r.metrics.distance_m, 400) << r.end_reason;
  EXPECT_EQ(r.end_reason, "distance");
  EXPECT_GE(r.route_length_m, 400);
}

INSTANTIATE_TEST_SUITE_P(Drive, JunctionScenario,
                         ::testing::Values("town", "grid:1", "spider:2", "random:3"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == ':') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace alvinn::drive
