#include "drive/world/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/error.h"
#include "drive/world/network_build.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::error_of;
using testing::ScratchDir;
using testing::write_text;

TEST(Scenario, AtLeastThreeBuiltinsWithTheDefaultFirst) {
  const auto list = builtin_scenarios();
  ASSERT_GE(list.size(), 3u);
  EXPECT_EQ(list[0].name, default_scenario_name());
  for (const auto& b : list) EXPECT_FALSE(b.description.empty()) << b.name;
}

TEST(Scenario, BuiltinsMaterialiseAndLoadWithTraffic) {
  ScratchDir dir("builtin");
  for (const auto& b : builtin_scenarios()) {
    const Scenario s = materialize_builtin(b.name, dir.file("b"));
    EXPECT_EQ(s.name, b.name);
    EXPECT_GT(s.traffic_vehicles, 0);
    // The town has no route of its own: one is planned per episode seed.
    EXPECT_NE(s.ego_route.empty(), b.name != "town") << b.name;
    EXPECT_TRUE(std::filesystem::exists(s.nodes_file));
  }
}

TEST(Scenario, UnknownBuiltinNamesTheChoices) {
  ScratchDir dir("unknown");
  const std::string msg = error_of([&] { resolve_scenario("nosuch", dir.path().string()); });
  EXPECT_NE(msg.find("nosuch"), std::string::npos);
  EXPECT_NE(msg.find("oval"), std::string::npos);
}

TEST(Scenario, MissingFileIsAnErrorNamingIt) {
  const std::string msg = error_of([] { load_scenario("/nonexistent/dir/x.toml"); });
  EXPECT_NE(msg.find("/nonexistent/dir/x.toml"), std::string::npos);
}

TEST(Scenario, MalformedTomlNamesFileAndLine) {
  ScratchDir dir("malformed");
  write_text(dir.file("bad.toml"), "name = \"x\"\n[network\nnet = 3\n");
  const std::string msg = error_of([&] { load_scenario(dir.file("bad.toml")); });
  EXPECT_NE(msg.find("bad.toml"), std::string::npos);
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
}

TEST(Scenario, AllProblemsAreReportedAtOnce) {
  ScratchDir dir("problems");
  write_text(dir.file("p.toml"),
             "name = \"p\"\nspeling = 1\n[network]\nnet = \"missing.net.xml\"\n[ego]\n"
             "target_speed_mps = -3\nlane = \"zero\"\n[episode]\ncontrol_hz = 1000\n");
  const std::string msg = error_of([&] { load_scenario(dir.file("p.toml")); });
  EXPECT_NE(msg.find("p.toml"), std::string::npos);
  EXPECT_NE(msg.find("5 problems:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("speling"), std::string::npos);
  EXPECT_NE(msg.find("missing.net.xml"), std::string::npos);
  EXPECT_NE(msg.find("target_speed_mps"), std::string::npos);
  EXPECT_NE(msg.find("ego.lane"), std::string::npos);
  EXPECT_NE(msg.find("control_hz"), std::string::npos);
}

TEST(Scenario, NetworkKindsAreExclusive) {
  ScratchDir dir("kinds");
  write_text(dir.file("k.toml"), "[network]\n");
  EXPECT_NE(error_of([&] { load_scenario(dir.file("k.toml")); }).find("exactly one"),
            std::string::npos);
}

TEST(Scenario, PathsResolveAgainstTheFilesFolder) {
  ScratchDir dir("paths");
  const Scenario s = load_scenario(testing::write_straight_scenario(dir));
  EXPECT_EQ(s.nodes_file, dir.file("straight.nod.xml"));
  EXPECT_EQ(s.ego_route, std::vector<std::string>{"fwd"});
  EXPECT_DOUBLE_EQ(s.target_speed_mps, 10);
  EXPECT_DOUBLE_EQ(s.control_hz, 10);
  EXPECT_DOUBLE_EQ(s.max_offset_m, 1.0);
}

TEST(Scenario, NetworkNetconvertRefusesNamesTheInput) {
  ScratchDir dir("refused");
  const std::string toml = testing::write_straight_scenario(dir);
  write_text(dir.file("straight.edg.xml"),
             "<edges><edge id=\"e\" from=\"a\" to=\"nowhere\"/></edges>");
  const Scenario s = load_scenario(toml);
  const std::string msg = error_of([&] { convert_network(s, dir.file("net")); });
  EXPECT_NE(msg.find("straight.edg.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("netconvert refused"), std::string::npos) << msg;
}

TEST(Scenario, ConvertNetworkWritesIntoTheWorkFolder) {
  ScratchDir dir("build");
  const Scenario s =
      convert_network(load_scenario(testing::write_straight_scenario(dir)), dir.file("net"));
  EXPECT_EQ(std::filesystem::path(s.net_file).parent_path(), dir.path() / "net");
  EXPECT_TRUE(std::filesystem::is_regular_file(s.net_file));
}

TEST(Scenario, PreparedWithALaneChoiceDrivesThatLaneUnderItsOwnName) {
  ScratchDir dir("prepare");
  const Scenario own = prepare_scenario("oval", dir.file("a"));
  const Scenario left = prepare_scenario("oval:lane=1", dir.file("b"));
  EXPECT_EQ(own.name, "oval");
  EXPECT_EQ(left.name, "oval-lane1");
  EXPECT_EQ(left.ego_lane, 1);
  EXPECT_NE(own.ego_lane, 1);
  EXPECT_EQ(std::filesystem::path(left.net_file).parent_path(), dir.path() / "b" / "net_oval");
  EXPECT_TRUE(std::filesystem::is_regular_file(left.net_file));
  const std::string msg = error_of([&] { prepare_scenario("oval:lane=x", dir.file("c")); });
  EXPECT_NE(msg.find("oval:lane=x"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NAME:lane=N"), std::string::npos) << msg;
}

}  // namespace
}  // namespace alvinn::drive
