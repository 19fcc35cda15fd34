#include "drive/suites/suite.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/error.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {
namespace {

Suite standard() { return resolve_suite("standard-v1"); }

TEST(Suite, StandardV1HashIsPinned) {
  // Changing anything in standard-v1 changes every number on the leaderboard: such a change
  // must ship as a new version (standard-v2), not as an edit of v1.
  EXPECT_EQ(suite_hash(standard()), "b83980b9b6fb5a5d") << suite_canonical_json(standard());
}

TEST(Suite, StandardV2IsV1PlusTheTownAndAGridWithCarlaInfractionsAndStuckEpisodes) {
  const Suite v1 = standard(), v2 = resolve_suite("standard-v2");
  EXPECT_EQ(v2.version, 2);
  EXPECT_EQ(v1.scoring.rules, 1);
  EXPECT_EQ(v1.stuck_s, 0);  // v1 ran without stuck detection, and still does
  EXPECT_EQ(v2.scoring.rules, 2);
  EXPECT_EQ(v2.stuck_s, 60);
  // CARLA leaderboard's coefficients (docs/SCORING.md, "standard-v2").
  EXPECT_EQ(v2.scoring.collision, 0.60);
  EXPECT_EQ(v2.scoring.red_light, 0.70);
  EXPECT_EQ(v2.scoring.yield_failure, 0.70);
  EXPECT_EQ(v2.scoring.intervention, 0.70);
  EXPECT_EQ(v2.scoring.lane_departure, 0.95);
  ASSERT_EQ(v2.conditions.size(), v1.conditions.size() + 2);
  for (std::size_t i = 0; i < v1.conditions.size(); ++i)
    EXPECT_EQ(v2.conditions[i].id, v1.conditions[i].id);
  // The junction scenarios: the built-in town (lights, turns both ways) and a generated grid;
  // with them v2 drives every built-in scenario.
  EXPECT_EQ(v2.conditions[v1.conditions.size()].scenario, "town");
  EXPECT_EQ(v2.conditions.back().generator, "grid");
  std::set<std::string> v2_scenarios;
  for (const auto& c : v2.conditions)
    if (c.kind == NetworkKind::kBuiltin) v2_scenarios.insert(c.scenario);
  for (const auto& b : builtin_scenarios()) EXPECT_TRUE(v2_scenarios.count(b.name)) << b.name;
  EXPECT_NE(suite_hash(v2), suite_hash(v1));
  // v1's canonical text has none of v2's keys (its hash is pinned above).
  EXPECT_EQ(suite_canonical_json(v1).find("red_light"), std::string::npos);
  EXPECT_NE(suite_canonical_json(v2).find("\"red_light\":0.7"), std::string::npos);
}

TEST(Suite, CanonicalJsonParsesBackToTheSameHash) {
  for (const Suite& s : builtin_suites()) {
    const Suite back = parse_suite(suite_canonical_json(s), "canonical");
    EXPECT_EQ(suite_hash(back), suite_hash(s)) << s.full_name();
    EXPECT_EQ(back.episode_count(), s.episode_count());
  }
}

TEST(Suite, AnyChangeChangesTheHash) {
  Suite s = standard();
  const std::string h = suite_hash(s);
  Suite a = s;
  a.conditions[0].seeds[0] += 1;
  Suite b = s;
  b.scoring.collision = 0.5;
  Suite c = s;
  c.version = 2;
  EXPECT_NE(suite_hash(a), h);
  EXPECT_NE(suite_hash(b), h);
  EXPECT_NE(suite_hash(c), h);
}

TEST(Suite, StandardCoversEveryBuiltinScenarioAGeneratedNetworkAndConditions) {
  const Suite s = standard();
  std::set<std::string> scenarios, traffic;
  bool generated = false, randomised = false, clear = false;
  for (const auto& c : s.conditions) {
    if (c.kind == NetworkKind::kBuiltin) scenarios.insert(c.scenario);
    generated = generated || c.kind == NetworkKind::kGenerated;
    randomised = randomised || c.appearance_randomised;
    clear = clear || !c.appearance_randomised;
    traffic.insert(c.traffic_label);
  }
  // standard-v1 predates the town (junction scenarios belong to its successor).
  for (const auto& b : builtin_scenarios()) {
    if (b.name == "town") continue;
    EXPECT_TRUE(scenarios.count(b.name)) << b.name;
  }
  EXPECT_TRUE(generated);
  EXPECT_TRUE(randomised);
  EXPECT_TRUE(clear);
  EXPECT_GE(traffic.size(), 2u);
}

TEST(Suite, EpisodesFollowConditionsThenSeeds) {
  const Suite s = standard();
  const auto eps = suite_episodes(s);
  ASSERT_EQ(static_cast<int>(eps.size()), s.episode_count());
  std::size_t i = 0;
  for (std::size_t c = 0; c < s.conditions.size(); ++c) {
    for (auto seed : s.conditions[c].seeds) {
      EXPECT_EQ(eps[i].index, static_cast<int>(i));
      EXPECT_EQ(eps[i].condition, static_cast<int>(c));
      EXPECT_EQ(eps[i].seed, seed);
      ++i;
    }
  }
}

TEST(Suite, ResolvesFullNameAndPlainName) {
  EXPECT_EQ(resolve_suite("standard").full_name(), "standard-v2");  // the newest
  EXPECT_EQ(resolve_suite("standard-v1").full_name(), "standard-v1");  // still there
  EXPECT_EQ(resolve_suite("test-tiny-v1").full_name(), "test-tiny-v1");
  EXPECT_THROW(resolve_suite("standard-v9"), Error);
}

TEST(Suite, ParseReportsEveryProblemAtOnce) {
  const std::string bad = R"({"name": "", "version": 0, "description": "x",
    "scoring": {"collision": 1.5, "intervention": 0.7, "lane_departure": 0.9},
    "conditions": [
      {"id": "a", "network": "builtin", "scenario": "nowhere", "traffic_vehicles": -1,
       "traffic": "t", "appearance": "foggy", "length_m": 0, "seeds": []},
      {"id": "a", "network": "teleport", "traffic_vehicles": 1, "traffic": "t",
       "appearance": "clear", "length_m": 10, "seeds": [1]}]})";
  try {
    parse_suite(bad, "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    for (const char* want :
         {"bad.json", "'name' must not be empty", "'version' must be", "penalty factors",
          "unknown built-in scenario 'nowhere'", "'traffic_vehicles' must be in 0..2000",
          "'appearance' must be", "'length_m' must be positive", "'seeds' must not be empty",
          "duplicate id 'a'", "'network' must be"}) {
      EXPECT_NE(m.find(want), std::string::npos) << want << " missing in: " << m;
    }
  }
}

TEST(Suite, WholeNumbersOutsideTheirTypeOrWithFractionsAreRefused) {
  // Found by the suite fuzzer: a seed of 1e22 reached nlohmann's double-to-integer
  // conversion, which is undefined behaviour; 3.7 traffic vehicles were read as 3.
  const std::string bad = R"({"name": "n", "version": 4294967297, "description": "x",
    "scoring": {"collision": 0.5, "intervention": 0.7, "lane_departure": 0.9},
    "conditions": [
      {"id": "a", "network": "generated", "generator": "rand", "net_seed": -7,
       "traffic_vehicles": 3.7, "traffic": "t", "appearance": "clear", "length_m": 10,
       "seeds": [10011111111111111111111, 1002]},
      {"id": "b", "network": "builtin", "scenario": "oval", "traffic_vehicles": 1,
       "traffic": "t", "appearance": "clear", "length_m": 10, "seeds": [1, -2]}]})";
  try {
    parse_suite(bad, "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    for (const char* want :
         {"'version' must be a whole number in [-2147483648, 2147483647]; 4294967297",
          "'net_seed' must be a whole number in [0, 18446744073709551615]; -7",
          "'traffic_vehicles' must be a whole number", "; 3.7 is not one",
          "conditions[0]: 'seeds' must hold whole numbers in [0, 18446744073709551615]; 1.0",
          "conditions[1]: 'seeds' must hold whole numbers", "; -2 is not one"}) {
      EXPECT_NE(m.find(want), std::string::npos) << want << " missing in: " << m;
    }
  }
}

TEST(Suite, MalformedJsonNamesTheFile) {
  try {
    parse_suite("{not json", "broken.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace alvinn::drive
