// Issue 15's acceptance, a sample of it (tools/acceptance-sweep.sh drives all of it): the
// scripted expert drives 2 km on every built-in scenario, on seeds of each generated family
// (grid, spider, random; 2 and 3 lanes; with and without signals) and on the OpenStreetMap
// extracts the tests write (osm_fixtures.h), with no intervention, no collision, no red light
// run, no failure to yield, no stuck end and the whole route completed. Real netgenerate,
// netconvert and SUMO through libsumo.
#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include "drive/drivers/expert.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/scenario.h"
#include "tests/drive/test_util.h"
#include "tests/drive/world/osm_fixtures.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

constexpr double kLengthM = 2000;

struct Case {
  std::string name;  // scenario name, or "osm:town" / "osm:motorway" / "osm:circuit"
  std::uint64_t seed = 1;
};

std::string test_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.name + "_seed" + std::to_string(info.param.seed);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class Acceptance : public ::testing::TestWithParam<Case> {};

TEST_P(Acceptance, TheExpertDrivesTwoKilometresWithoutAnInfraction) {
  const Case& c = GetParam();
  ScratchDir dir("acceptance-" + test_name({c, 0}));
  Scenario s;
  if (c.name.rfind("osm:", 0) == 0) {
    const std::string kind = c.name.substr(4);
    const std::string osm = kind == "town"       ? testing::osm_town()
                            : kind == "motorway" ? testing::osm_motorway()
                                                 : testing::osm_circuit();
    testing::write_text(dir.file(kind + ".osm"), osm);
    // As `alvinn drive --osm FILE`: 30 vehicles of traffic.
    s = prepare_network_scenario(dir.file(kind + ".osm"), 30, c.seed, dir.path().string());
  } else {
    s = prepare_scenario(c.name, dir.path().string());
  }
  Expert expert;
  EpisodeOptions opt;
  opt.seed = c.seed;
  opt.length_m = kLengthM;
  const EpisodeResult r = run_episode(s, expert, opt);
  std::string infractions;
  for (const auto& line : r.infractions) infractions += "\n  " + line;
  const EpisodeMetrics& m = r.metrics;
  EXPECT_EQ(r.end_reason, "distance") << r.end_detail << infractions;
  EXPECT_GE(m.distance_m, kLengthM);
  EXPECT_EQ(m.interventions, 0) << infractions;
  EXPECT_EQ(m.collisions, 0) << infractions;
  EXPECT_EQ(m.red_lights, 0) << infractions;
  EXPECT_EQ(m.yield_failures, 0) << infractions;
  EXPECT_GE(m.route_completion(), 0.999) << infractions;
}

INSTANTIATE_TEST_SUITE_P(
    Builtin, Acceptance,
    ::testing::Values(Case{"oval", 1}, Case{"country", 1}, Case{"boulevard", 1},
                      Case{"town", 1}),
    test_name);
INSTANTIATE_TEST_SUITE_P(Osm, Acceptance,
                         ::testing::Values(Case{"osm:town", 1}, Case{"osm:motorway", 1},
                                           Case{"osm:circuit", 1}),
                         test_name);
// Seeds 1-3 of each family, each with another lane count / signal setting (chosen before
// they were run; two of the nine failed, below).
INSTANTIATE_TEST_SUITE_P(
    Generated, Acceptance,
    ::testing::Values(Case{"grid:1", 1}, Case{"grid:2:lanes=3:signals=0", 1},
                      Case{"grid:3:lanes=3", 1}, Case{"spider:2:lanes=3:signals=0", 1},
                      Case{"spider:3:signals=0", 1}, Case{"random:1", 1},
                      Case{"random:3:signals=0", 1}),
    test_name);
// Known failures until yield15 (2026-12-22), now passing: spider:1 was hit at 93.8 s by a
// vehicle entering the junction from the right at 0.6 m/s (SUMO had counted the ego past its
// link while its rear was still in the junction); random:2:lanes=3 at 135.9 s by a vehicle
// on its left at 17.3 m/s (a change across two lanes, begun without looking at either).
INSTANTIATE_TEST_SUITE_P(FormerKnownFailures, Acceptance,
                         ::testing::Values(Case{"spider:1", 1}, Case{"random:2:lanes=3", 1}),
                         test_name);

// Known failures until expert15c (2026-12-22), now passing. spider:11:lanes=3:signals=0 was
// hit at 26.5 s by the car following it on its lane: in its 45 degree left turn SUMO had the
// ego on the left lane, the one whose end its front was nearest (World.
// EgoInAJunctionStaysOnTheLaneItCameBy). spider:20:signals=0 was hit at 106.5 s by a car that
// turned into the other lane of its next road and changed into it at once (PlannerOnSumo.
// WaitsForPriorityCarsTurningIntoTheOtherLaneOfItsRoad). spider:4:lanes=3:signals=0 ended
// stuck behind a traffic car that stood 60 s at its give-way line; it does so in SUMO alone,
// without the ego (below).
INSTANTIATE_TEST_SUITE_P(FormerKnownFailures2, Acceptance,
                         ::testing::Values(Case{"spider:11:lanes=3:signals=0", 11},
                                           Case{"spider:20:signals=0", 20},
                                           Case{"spider:4:lanes=3:signals=0", 4}),
                         test_name);

// On spider:4:lanes=3:signals=0 (seed 4) a traffic car stands at the end of its lane before
// a give-way line from 26 s on and SUMO never lets it go (it would teleport it after its
// --time-to-teleport, 300 s); replayed in SUMO without the ego it stands there too. The ego
// waits behind it. The world removes it after WorldOptions::traffic_patience_s and says so.
TEST(AcceptanceTraffic, AStalledTrafficCarAheadIsRemovedAndCounted) {
  ScratchDir dir("acceptance-stalled");
  const Scenario s = prepare_scenario("spider:4:lanes=3:signals=0", dir.path().string());
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 4;
  opt.length_m = 600;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_EQ(r.end_reason, "distance") << r.end_detail;
  EXPECT_GE(r.metrics.traffic_removed, 1);
  EXPECT_EQ(r.metrics.collisions, 0);
}

}  // namespace
}  // namespace alvinn::drive
