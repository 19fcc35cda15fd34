// `alvinn net` and `--osm` end to end (issue 15): the real binary, real netconvert and SUMO,
// OpenStreetMap extracts written by the test; bad networks refused with one error naming the
// file, a non-zero exit and nothing written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "tests/alvinn_binary.h"
#include "tests/drive/test_util.h"
#include "tests/drive/world/osm_fixtures.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
using testing::write_text;
namespace fs = std::filesystem;

using CmdResult = alvinn::testing::CommandResult;

// The real binary, run from / (so that only the absolute paths given reach it).
CmdResult alvinn(const std::string& args) {
  return alvinn::testing::run_command("cd / && " + alvinn::testing::alvinn_binary() + " " + args);
}

bool has(const CmdResult& r, const std::string& part) {
  return r.output.find(part) != std::string::npos;
}

TEST(NetCommand, ImportsATownAndSaysWhatItMade) {
  ScratchDir dir("cmd-net-town");
  write_text(dir.file("town.osm"), testing::osm_town());
  const CmdResult r =
      alvinn("net --osm " + dir.file("town.osm") + " --out " + dir.file("town.net.xml"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir.file("town.net.xml")));
  EXPECT_TRUE(has(r, "wrote " + dir.file("town.net.xml"))) << r.output;
  EXPECT_TRUE(has(r, "road: ")) << r.output;
  EXPECT_TRUE(has(r, "junctions: ")) << r.output;
  EXPECT_FALSE(has(r, "with traffic lights: 0\n")) << r.output;
  EXPECT_TRUE(has(r, "lanes by vehicle class:")) << r.output;
  EXPECT_TRUE(has(r, "ego: vehicle class passenger")) << r.output;
  // The written network is described the same way by --net.
  const CmdResult again = alvinn("net --net " + dir.file("town.net.xml"));
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(again.output, r.output.substr(r.output.find("road: "))) << again.output;
}

TEST(NetCommand, ACircuitForOneClassIsDrivenAsThatClass) {
  ScratchDir dir("cmd-net-circuit");
  write_text(dir.file("c.osm"), testing::osm_circuit());
  const CmdResult r =
      alvinn("net --osm " + dir.file("c.osm") + " --out " + dir.file("c.net.xml"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r, "lanes open to every class: 0")) << r.output;
  EXPECT_TRUE(has(r, "ego: vehicle class vip")) << r.output;
  // Asked to be a passenger car there: the one error, with the classes it does allow.
  const CmdResult car = alvinn("net --net " + dir.file("c.net.xml") + " --vclass passenger");
  EXPECT_EQ(car.code, 1) << car.output;
  EXPECT_TRUE(has(car, "allow only: vip")) << car.output;
}

TEST(NetCommand, DriveTakesOsmAndTheSameSeedGivesTheSameBytes) {
  ScratchDir dir("cmd-net-drive");
  write_text(dir.file("town.osm"), testing::osm_town());
  for (const char* run : {"a", "b"}) {
    const CmdResult r =
        alvinn("drive --osm " + dir.file("town.osm") +
                   " --length-m 200 --traffic 15 --seed 4 --quiet --out " + dir.file(run));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const std::string a = testing::read_text(dir.file("a/episode_000.fcd.xml"));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, testing::read_text(dir.file("b/episode_000.fcd.xml")));
}

// Each bad network: exit non-zero, one error naming the user's file, nothing written.
TEST(NetCommand, BadNetworksAreOneErrorNamingTheFileAndWriteNothing) {
  ScratchDir dir("cmd-net-bad");
  write_text(dir.file("junk.net.xml"), "not XML\n");
  write_text(dir.file("empty.net.xml"), "");
  write_text(dir.file("broken.osm"), "<osm version=\"0.6\"><node id=\"1\"");
  write_text(dir.file("c.osm"), testing::osm_circuit());
  write_text(dir.file("tram.toml"),
             "name = \"tram\"\n[network]\nosm = \"c.osm\"\n[ego]\nvclass = \"tram\"\n");
  // No route between the given points: an edge that does not lead to the next.
  testing::write_straight_scenario(dir);
  write_text(dir.file("noroute.toml"),
             "name = \"noroute\"\n[network]\nnodes = \"straight.nod.xml\"\nedges = "
             "\"straight.edg.xml\"\n[ego]\nroute = [\"fwd\", \"fwd\"]\n");
  struct Case {
    std::string args, file, words;
  };
  const Case cases[] = {
      {"drive --net " + dir.file("junk.net.xml"), dir.file("junk.net.xml"), "netconvert refused"},
      {"drive --net " + dir.file("empty.net.xml"), dir.file("empty.net.xml"), "is empty"},
      {"drive --osm " + dir.file("broken.osm"), dir.file("broken.osm"),
       "netconvert refused the OpenStreetMap file"},
      {"drive --scenario " + dir.file("tram.toml"), dir.file("tram.toml"),
       "no lane of the network is open to the ego's vehicle class 'tram'"},
      {"drive --scenario " + dir.file("noroute.toml"), dir.file("noroute.toml"),
       "edge 'fwd' does not lead to 'fwd'"},
  };
  for (const Case& c : cases) {
    const CmdResult r = alvinn(c.args + " --out " + dir.file("out"));
    EXPECT_NE(r.code, 0) << c.args << "\n" << r.output;
    EXPECT_TRUE(has(r, c.file)) << r.output;
    EXPECT_TRUE(has(r, c.words)) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("out"))) << c.args;
  }
  const CmdResult net =
      alvinn("net --osm " + dir.file("broken.osm") + " --out " + dir.file("b.net.xml"));
  EXPECT_NE(net.code, 0) << net.output;
  EXPECT_TRUE(has(net, dir.file("broken.osm"))) << net.output;
  EXPECT_FALSE(fs::exists(dir.file("b.net.xml")));
}

}  // namespace
}  // namespace alvinn::drive
