// `alvinn drive` / `alvinn scenarios` end to end: the real binary, real SUMO, networks made
// by netgenerate in the test.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drive/world/subprocess.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
namespace fs = std::filesystem;

const std::string kAlvinn = std::string(ALVINN_BINARY_DIR) + "/tools/alvinn";

struct CmdResult {
  int status;
  std::string output;
};

CmdResult alvinn(const std::string& args, const ScratchDir& dir) {
  const std::string log = dir.file("log.txt");
  fs::remove(log);
  const std::string cmd = "cd / && " + kAlvinn + " " + args + " > " + log + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
}

nlohmann::json stats(const std::string& dir) {
  std::ifstream in(dir + "/stats.json");
  return nlohmann::json::parse(in);
}

TEST(DriveCommand, ScenariosListsTheBuiltins) {
  ScratchDir dir("cmd-scenarios");
  const CmdResult r = alvinn("scenarios", dir);
  EXPECT_EQ(r.status, 0);
  for (const char* n : {"oval", "country", "boulevard", "[default]"}) {
    EXPECT_NE(r.output.find(n), std::string::npos) << r.output;
  }
}

TEST(DriveCommand, WritesStatsTrajectoriesAndTheNetworkFromAnyFolder) {
  ScratchDir dir("cmd-basic");
  const std::string out = dir.file("out");
  const CmdResult r = alvinn("drive --scenario oval --episodes 1 --length-m 300 --out " + out, dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("all"), std::string::npos);  // the summary table
  const auto j = stats(out);
  EXPECT_EQ(j["episodes"].size(), 1u);
  EXPECT_GE(j["aggregate"]["km"].get<double>(), 0.3);
  EXPECT_EQ(j["aggregate"]["interventions"].get<int>(), 0);
  EXPECT_TRUE(fs::is_regular_file(out + "/episode_000.csv"));
  EXPECT_TRUE(fs::is_regular_file(out + "/network.net.xml"));
  std::ifstream fcd(out + "/episode_000.fcd.xml");
  std::string first, second;
  std::getline(fcd, first);
  std::getline(fcd, second);
  EXPECT_EQ(second, "<fcd-export>");
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
}

TEST(DriveCommand, TwoWorkersGiveTheSameStatsAsOne) {
  ScratchDir dir("cmd-workers");
  const std::string args =
      "drive --scenario boulevard --episodes 3 --length-m 250 --seed 4 --quiet";
  ASSERT_EQ(alvinn(args + " --workers 1 --out " + dir.file("w1"), dir).status, 0);
  ASSERT_EQ(alvinn(args + " --workers 2 --out " + dir.file("w2"), dir).status, 0);
  auto a = stats(dir.file("w1")), b = stats(dir.file("w2"));
  EXPECT_EQ(a["episodes"], b["episodes"]);
  EXPECT_EQ(a["aggregate"], b["aggregate"]);
  std::ifstream t1(dir.file("w1") + "/episode_002.csv"), t2(dir.file("w2") + "/episode_002.csv");
  std::stringstream s1, s2;
  s1 << t1.rdbuf();
  s2 << t2.rdbuf();
  EXPECT_EQ(s1.str(), s2.str());
}

TEST(DriveCommand, AKilledWorkerIsRecordedAndTheRunCompletes) {
  ScratchDir dir("cmd-kill");
  const CmdResult r = alvinn(
      "drive --episodes 2 --length-m 200 --debug-kill-episode 1 --out " + dir.file("o"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = stats(dir.file("o"));
  EXPECT_EQ(j["episodes"][1]["attempts"].get<int>(), 2);
  EXPECT_TRUE(j["episodes"][1]["ok"].get<bool>());
  EXPECT_NE(j["episodes"][1]["failures"][0].get<std::string>().find("killed by signal 9"),
            std::string::npos);
  EXPECT_EQ(j["episodes"][0]["attempts"].get<int>(), 1);
}

TEST(DriveCommand, BadScenarioFailsNamingTheFileAndWritesNothing) {
  ScratchDir dir("cmd-bad");
  testing::write_text(dir.file("bad.toml"), "name = 3\n[network\n");
  const CmdResult r =
      alvinn("drive --scenario " + dir.file("bad.toml") + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("bad.toml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(DriveCommand, NonexistentRouteEdgeFailsNamingTheScenario) {
  ScratchDir dir("cmd-route");
  const std::string toml = testing::write_straight_scenario(dir);
  std::string text;
  {
    std::ifstream in(toml);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  text.replace(text.find("[\"fwd\"]"), 7, "[\"fwd\", \"ghost\"]");
  testing::write_text(toml, text);
  const CmdResult r = alvinn("drive --scenario " + toml + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("straight.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ghost"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(DriveCommand, MissingNetworkFileFails) {
  ScratchDir dir("cmd-nonet");
  const CmdResult r =
      alvinn("drive --net " + dir.file("none.net.xml") + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("none.net.xml"), std::string::npos) << r.output;
}

class NetgenerateNetwork : public ::testing::TestWithParam<std::string> {};

// Acceptance: `alvinn drive --net` on networks netgenerate makes here (with its default
// junction-internal lanes, which drive rebuilds away).
TEST_P(NetgenerateNetwork, DrivesAnAutomaticRouteWithTraffic) {
  ScratchDir dir("cmd-net-" + GetParam());
  const std::string net = dir.file("gen.net.xml");
  std::vector<std::string> argv = {"netgenerate", "--seed", "5", "-o", net};
  if (GetParam() == "grid") {
    argv.insert(argv.end(), {"--grid", "--grid.number", "4", "--grid.length", "200"});
  } else {
    argv.insert(argv.end(), {"--rand", "--rand.iterations", "60", "--rand.min-distance", "120"});
  }
  ASSERT_EQ(run_command(argv, dir.file("netgenerate.log")), 0)
      << tail_of_file(dir.file("netgenerate.log"), 5);
  const CmdResult r = alvinn(
      "drive --net " + net + " --episodes 1 --length-m 400 --traffic 15 --out " + dir.file("o"),
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = stats(dir.file("o"));
  const auto& e = j["episodes"][0];
  ASSERT_TRUE(e["ok"].get<bool>());
  EXPECT_GT(e["route_length_m"].get<double>(), 300.0);
  EXPECT_GT(e["metrics"]["distance_m"].get<double>(), 250.0);
  EXPECT_GT(e["metrics"]["mean_traffic_vehicles"].get<double>(), 5.0);
  EXPECT_EQ(e["metrics"]["collisions"].get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Drive, NetgenerateNetwork, ::testing::Values("grid", "random"));

}  // namespace
}  // namespace alvinn::drive
