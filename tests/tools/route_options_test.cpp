// `alvinn drive --route / --from / --to`, `alvinn scenarios` with the town and the generated
// families, and `alvinn render --net` / a generated scenario: the real binary, real SUMO,
// netgenerate and OSMesa.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/alvinn_binary.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
namespace fs = std::filesystem;

using CmdResult = alvinn::testing::CommandResult;

// The real binary, run from / (so that only the absolute paths given reach it).
CmdResult alvinn(const std::string& args) {
  return alvinn::testing::run_command("cd / && " + alvinn::testing::alvinn_binary() + " " + args);
}

nlohmann::json stats(const std::string& dir) {
  std::ifstream in(dir + "/stats.json");
  return nlohmann::json::parse(in);
}

TEST(RouteOptions, ScenariosListsTheTownAndTheFamilies) {
  ScratchDir dir("cmd-scen-list");
  const CmdResult r = alvinn("scenarios");
  EXPECT_EQ(r.code, 0);
  for (const char* n : {"town", "grid:SEED", "spider:SEED", "random:SEED", "lanes="})
    EXPECT_NE(r.output.find(n), std::string::npos) << r.output;
}

TEST(RouteOptions, FromToDrivesToTheDestinationAndEndsThere) {
  ScratchDir dir("cmd-fromto");
  const std::string out = dir.file("out");
  const CmdResult r = alvinn(
      "drive --scenario town --from j00_j10 --to j20_j21 --traffic 0 --length-m 5000 --quiet "
      "--out " +
          out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = stats(out);
  ASSERT_EQ(j["episodes"].size(), 1u);
  EXPECT_EQ(j["episodes"][0]["end_reason"], "route_end") << j.dump();
  // Two blocks east and one north: about 400 m, not the 5 km asked for.
  EXPECT_LT(j["aggregate"]["km"].get<double>(), 0.5);
  EXPECT_GT(j["aggregate"]["km"].get<double>(), 0.2);
}

TEST(RouteOptions, GivenRouteIsDriven) {
  ScratchDir dir("cmd-route");
  const std::string out = dir.file("out");
  const CmdResult r = alvinn(
      "drive --scenario town --route j00_j10,j10_j20,j20_j30,j30_j31 --traffic 0 --quiet --out " +
          out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(stats(out)["episodes"][0]["end_reason"], "route_end");
}

TEST(RouteOptions, BadRoutesFailClearlyAndWriteNothing) {
  ScratchDir dir("cmd-route-bad");
  const std::string out = dir.file("out");
  struct Case {
    std::string args, words;
  };
  const Case cases[] = {
      {"--scenario town --from j00_j10 --to nosuchedge", "'nosuchedge'"},
      {"--scenario town --route j00_j10,j30_j31", "does not lead to 'j30_j31'"},
      {"--scenario town --from nowhere", "'nowhere'"},
  };
  for (const Case& c : cases) {
    const CmdResult r = alvinn("drive " + c.args + " --traffic 0 --out " + out);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.words), std::string::npos) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find("town.toml"), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out + "/stats.json")) << c.args;
  }
  // No route between two edges of a user's network names that network.
  const std::string net = dir.file("line.net.xml");
  testing::write_text(dir.file("l.nod.xml"),
                      "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"b\" x=\"500\" y=\"0\"/>"
                      "</nodes>\n");
  testing::write_text(dir.file("l.edg.xml"),
                      "<edges><edge id=\"fwd\" from=\"a\" to=\"b\" numLanes=\"1\"/>"
                      "<edge id=\"back\" from=\"b\" to=\"a\" numLanes=\"1\"/></edges>\n");
  ASSERT_EQ(std::system(("netconvert -n " + dir.file("l.nod.xml") + " -e " + dir.file("l.edg.xml") +
                         " -o " + net + " > /dev/null 2>&1")
                            .c_str()),
            0);
  const CmdResult r =
      alvinn("drive --net " + net + " --from fwd --to back --traffic 0 --out " + out);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("line.net.xml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no route from edge 'fwd' to edge 'back'"), std::string::npos)
      << r.output;
  // --route and --from do not go together; --to needs --from.
  EXPECT_NE(alvinn("drive --scenario town --route a,b --from c --out " + out).code, 0);
  EXPECT_NE(alvinn("drive --scenario town --to c --out " + out).code, 0);
  EXPECT_FALSE(fs::exists(out + "/stats.json"));
}

TEST(RouteOptions, RenderTakesANetworkAndGeneratedScenarios) {
  ScratchDir dir("cmd-render-net");
  const CmdResult g = alvinn("render --scenario grid:2 --time 6 --out " + dir.file("g"));
  ASSERT_EQ(g.code, 0) << g.output;
  EXPECT_TRUE(fs::is_regular_file(dir.file("g_ego.png")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("g_bev.png")));
  ASSERT_EQ(std::system(("netgenerate --grid --grid.number 3 --grid.length 150 -o " +
                         dir.file("n.net.xml") + " > /dev/null 2>&1")
                            .c_str()),
            0);
  const CmdResult n =
      alvinn("render --net " + dir.file("n.net.xml") + " --time 4 --out " + dir.file("n"));
  ASSERT_EQ(n.code, 0) << n.output;
  EXPECT_TRUE(fs::is_regular_file(dir.file("n_ego.png")));
}

}  // namespace
}  // namespace alvinn::drive
