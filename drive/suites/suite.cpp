#include "drive/suites/suite.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

#include "common/error.h"
#include "common/hash.h"
#include "common/json_whole.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {
namespace {

using nlohmann::json;

const char* kind_name(NetworkKind k) {
  return k == NetworkKind::kBuiltin ? "builtin" : "generated";
}

json condition_json(const SuiteCondition& c) {
  json j{{"id", c.id},
         {"network", kind_name(c.kind)},
         {"traffic_vehicles", c.traffic_vehicles},
         {"traffic", c.traffic_label},
         {"appearance", c.appearance_randomised ? "randomised" : "clear"},
         {"length_m", c.length_m},
         {"seeds", c.seeds}};
  if (c.kind == NetworkKind::kBuiltin) {
    j["scenario"] = c.scenario;
  } else {
    j["generator"] = c.generator;
    j["net_seed"] = c.net_seed;
  }
  return j;
}

SuiteCondition condition(std::string scenario, int traffic, std::string traffic_label,
                         bool randomised, double length_m, std::vector<std::uint64_t> seeds) {
  SuiteCondition c;
  c.id = scenario + "/" + traffic_label + "/" + (randomised ? "randomised" : "clear");
  c.scenario = std::move(scenario);
  c.traffic_vehicles = traffic;
  c.traffic_label = std::move(traffic_label);
  c.appearance_randomised = randomised;
  c.length_m = length_m;
  c.seeds = std::move(seeds);
  return c;
}

Suite standard_v1() {
  Suite s;
  s.name = "standard";
  s.version = 1;
  s.description =
      "Every built-in track (oval, country, boulevard) and a netgenerate random network no "
      "policy trains on; nominal and dense traffic; the nominal look and randomised "
      "appearance; 1 km per episode, 2 seeds per condition.";
  const double len = 1000;
  const std::vector<std::uint64_t> seeds = {1001, 1002};
  s.conditions.push_back(condition("oval", 30, "nominal", false, len, seeds));
  s.conditions.push_back(condition("oval", 60, "dense", false, len, seeds));
  s.conditions.push_back(condition("oval", 30, "nominal", true, len, seeds));
  s.conditions.push_back(condition("country", 40, "nominal", false, len, seeds));
  s.conditions.push_back(condition("country", 40, "nominal", true, len, seeds));
  s.conditions.push_back(condition("boulevard", 50, "nominal", false, len, seeds));
  s.conditions.push_back(condition("boulevard", 90, "dense", false, len, seeds));
  SuiteCondition g = condition("random-net", 25, "nominal", false, len, seeds);
  g.kind = NetworkKind::kGenerated;
  g.scenario.clear();
  g.generator = "rand";
  g.net_seed = 7;
  s.conditions.push_back(g);
  return s;
}

// standard-v2: v1's conditions, the built-in town (traffic lights, turns both ways) and a
// generated grid of junctions, CARLA's infractions in the score and stuck episodes ended
// after 60 s.
Suite standard_v2() {
  Suite s = standard_v1();
  s.version = 2;
  s.description =
      "standard-v1's conditions (every built-in track, a netgenerate random network, nominal "
      "and dense traffic, nominal and randomised looks) plus the built-in town (traffic "
      "lights, give-way junctions, turns both ways) and a netgenerate 4x4 grid with "
      "junction turns; CARLA leaderboard infractions (red lights, failures to yield, off-road, "
      "missed turns) in the score; an ego that stands still 60 s ends stuck; 1 km per "
      "episode, 2 seeds per condition.";
  s.scoring.rules = 2;
  s.stuck_s = 60;
  s.conditions.push_back(condition("town", 40, "nominal", false, 1000, {1001, 1002}));
  SuiteCondition g = condition("grid-net", 25, "nominal", false, 1000, {1001, 1002});
  g.kind = NetworkKind::kGenerated;
  g.scenario.clear();
  g.generator = "grid";
  g.net_seed = 3;
  s.conditions.push_back(g);
  return s;
}

Suite test_tiny_v1() {
  Suite s;
  s.name = "test-tiny";
  s.version = 1;
  s.description = "Two short episodes on the oval (one with randomised appearance), for tests.";
  s.conditions.push_back(condition("oval", 10, "light", false, 150, {5}));
  s.conditions.push_back(condition("oval", 10, "light", true, 150, {6}));
  return s;
}

// Collects problems while reading a JSON object, so that all of them are reported at once.
class Reader {
 public:
  explicit Reader(Problems& problems) : problems_(problems) {}

  template <typename T>
  T get(const json& obj, const std::string& key, const std::string& where, T fallback) {
    if (!obj.is_object() || !obj.contains(key)) {
      problems_.add(where + ": missing '" + key + "'");
      return fallback;
    }
    const json& v = obj.at(key);
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      if (!json_holds_whole<T>(v)) return wrong<T>(where, key, v, fallback);
    } else if constexpr (is_vector_v<T>) {
      using E = typename T::value_type;
      if constexpr (std::is_integral_v<E>) {
        if (!v.is_array()) return wrong<E>(where, key, v, fallback);
        for (const json& e : v) {
          if (!json_holds_whole<E>(e)) return wrong<E>(where, key, e, fallback);
        }
      }
    }
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      problems_.add(where + ": '" + key + "' has the wrong type");
      return fallback;
    }
  }

 private:
  template <typename T>
  struct is_vector : std::false_type {};
  template <typename E>
  struct is_vector<std::vector<E>> : std::true_type {};
  template <typename T>
  static constexpr bool is_vector_v = is_vector<T>::value;

  // "'seeds' must hold whole numbers in [0, 18446744073709551615]; 1.0011e+22 is not one".
  template <typename E, typename T>
  T wrong(const std::string& where, const std::string& key, const json& v, T fallback) {
    const bool list = is_vector_v<T>;
    problems_.add(where + ": '" + key + "' must " +
                  (list ? "hold whole numbers" : "be a whole number") +
                  " in " + json_whole_bounds<E>() + "; " + v.dump() + " is not one");
    return fallback;
  }

  Problems& problems_;
};

}  // namespace

int Suite::episode_count() const {
  int n = 0;
  for (const auto& c : conditions) n += static_cast<int>(c.seeds.size());
  return n;
}

std::vector<SuiteEpisode> suite_episodes(const Suite& suite) {
  std::vector<SuiteEpisode> out;
  for (std::size_t c = 0; c < suite.conditions.size(); ++c) {
    for (std::uint64_t seed : suite.conditions[c].seeds) {
      out.push_back({static_cast<int>(out.size()), static_cast<int>(c), seed});
    }
  }
  return out;
}

std::string suite_canonical_json(const Suite& suite) {
  json conds = json::array();
  for (const auto& c : suite.conditions) conds.push_back(condition_json(c));
  json scoring{{"collision", suite.scoring.collision},
               {"intervention", suite.scoring.intervention},
               {"lane_departure", suite.scoring.lane_departure}};
  // Keys that v1 did not have appear only when used, so that v1's text (and hash) stay.
  if (suite.scoring.rules >= 2) {
    scoring["rules"] = suite.scoring.rules;
    scoring["red_light"] = suite.scoring.red_light;
    scoring["yield_failure"] = suite.scoring.yield_failure;
    scoring["off_road"] = "1 - off_road_m / length_m";
  }
  json j{{"name", suite.name},
         {"version", suite.version},
         {"description", suite.description},
         {"scoring", std::move(scoring)},
         {"conditions", std::move(conds)}};
  if (suite.stuck_s > 0) j["stuck_s"] = suite.stuck_s;
  return j.dump();
}

std::string suite_hash(const Suite& suite) {
  const std::string text = suite_canonical_json(suite);
  return hex64(fnv1a64_text(text));
}

Suite test_tiny_v2() {
  Suite s = test_tiny_v1();
  s.version = 2;
  s.description = "test-tiny-v1 scored with standard-v2's rules, for tests.";
  s.scoring.rules = 2;
  s.stuck_s = 60;
  return s;
}

std::vector<Suite> builtin_suites() {
  return {standard_v2(), standard_v1(), test_tiny_v1(), test_tiny_v2()};
}

Suite parse_suite(std::string_view json_text, const std::string& file) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    throw Error(file, std::string("not valid JSON: ") + e.what());
  }
  Problems problems;
  Reader r(problems);
  Suite s;
  s.name = r.get<std::string>(j, "name", "suite", "");
  s.version = r.get<int>(j, "version", "suite", 0);
  s.description = r.get<std::string>(j, "description", "suite", "");
  if (s.name.empty()) problems.add("suite: 'name' must not be empty");
  if (s.version < 1) problems.add("suite: 'version' must be at least 1");
  const json sc = j.is_object() && j.contains("scoring") ? j["scoring"] : json::object();
  s.scoring.collision = r.get<double>(sc, "collision", "scoring", 0.6);
  s.scoring.intervention = r.get<double>(sc, "intervention", "scoring", 0.7);
  s.scoring.lane_departure = r.get<double>(sc, "lane_departure", "scoring", 0.95);
  s.scoring.rules = sc.is_object() && sc.contains("rules") ? r.get<int>(sc, "rules", "scoring", 1) : 1;
  if (s.scoring.rules != 1 && s.scoring.rules != 2) problems.add("scoring: 'rules' must be 1 or 2");
  if (s.scoring.rules >= 2) {
    s.scoring.red_light = r.get<double>(sc, "red_light", "scoring", 0.7);
    s.scoring.yield_failure = r.get<double>(sc, "yield_failure", "scoring", 0.7);
    if (r.get<std::string>(sc, "off_road", "scoring", "") != "1 - off_road_m / length_m")
      problems.add("scoring: 'off_road' must be \"1 - off_road_m / length_m\"");
  }
  for (double p : {s.scoring.collision, s.scoring.intervention, s.scoring.lane_departure,
                   s.scoring.red_light, s.scoring.yield_failure}) {
    if (!(p > 0 && p <= 1)) problems.add("scoring: penalty factors must be in (0, 1]");
  }
  if (j.is_object() && j.contains("stuck_s")) {
    s.stuck_s = r.get<double>(j, "stuck_s", "suite", 0);
    if (!(s.stuck_s >= 0 && s.stuck_s <= 1e6)) problems.add("suite: 'stuck_s' must be in [0, 1e6]");
  }
  const json conds = j.is_object() && j.contains("conditions") ? j["conditions"] : json();
  if (!conds.is_array() || conds.empty()) {
    problems.add("suite: 'conditions' must be a non-empty array");
  }
  std::set<std::string> ids;
  std::size_t episodes = 0;
  std::vector<std::string> builtin_names;
  for (const auto& b : builtin_scenarios()) builtin_names.push_back(b.name);
  for (std::size_t i = 0; conds.is_array() && i < conds.size(); ++i) {
    const json& cj = conds[i];
    const std::string where = "conditions[" + std::to_string(i) + "]";
    SuiteCondition c;
    c.id = r.get<std::string>(cj, "id", where, "");
    if (c.id.empty()) problems.add(where + ": 'id' must not be empty");
    if (!ids.insert(c.id).second) problems.add(where + ": duplicate id '" + c.id + "'");
    const std::string kind = r.get<std::string>(cj, "network", where, "builtin");
    if (kind == "builtin") {
      c.kind = NetworkKind::kBuiltin;
      c.scenario = r.get<std::string>(cj, "scenario", where, "");
      bool known = false;
      for (const auto& n : builtin_names) known = known || n == c.scenario;
      if (!known) problems.add(where + ": unknown built-in scenario '" + c.scenario + "'");
    } else if (kind == "generated") {
      c.kind = NetworkKind::kGenerated;
      c.generator = r.get<std::string>(cj, "generator", where, "");
      c.net_seed = r.get<std::uint64_t>(cj, "net_seed", where, 1);
      if (c.generator != "rand" && c.generator != "grid") {
        problems.add(where + ": 'generator' must be \"rand\" or \"grid\"");
      }
    } else {
      problems.add(where + ": 'network' must be \"builtin\" or \"generated\"");
    }
    c.traffic_vehicles = r.get<int>(cj, "traffic_vehicles", where, 0);
    c.traffic_label = r.get<std::string>(cj, "traffic", where, "");
    const std::string look = r.get<std::string>(cj, "appearance", where, "clear");
    if (look != "clear" && look != "randomised") {
      problems.add(where + ": 'appearance' must be \"clear\" or \"randomised\"");
    }
    c.appearance_randomised = look == "randomised";
    c.length_m = r.get<double>(cj, "length_m", where, 0);
    c.seeds = r.get<std::vector<std::uint64_t>>(cj, "seeds", where, {});
    // The ranges of the scenario keys these override (drive/world/scenario.h).
    const Range& traffic = scenario_key_range("traffic.vehicles");
    const Range& length = scenario_key_range("episode.length_m");
    if (!traffic.contains(c.traffic_vehicles))
      problems.add(where + ": 'traffic_vehicles' must be " + traffic.describe());
    if (!(c.length_m > 0 && length.contains(c.length_m)))
      problems.add(where + ": 'length_m' must be positive and " + length.describe());
    if (c.seeds.empty()) problems.add(where + ": 'seeds' must not be empty");
    episodes += c.seeds.size();
    s.conditions.push_back(std::move(c));
    if (episodes > kMaxSuiteEpisodes || problems.list().size() > 50) break;
  }
  if (episodes > kMaxSuiteEpisodes)
    problems.add("suite: more than " + std::to_string(kMaxSuiteEpisodes) + " episodes");
  problems.throw_if_any(file);
  return s;
}

Suite resolve_suite(const std::string& name_or_file) {
  const auto suites = builtin_suites();
  const Suite* newest = nullptr;
  for (const auto& s : suites) {
    if (s.full_name() == name_or_file) return s;
    if (s.name == name_or_file && (!newest || s.version > newest->version)) newest = &s;
  }
  if (newest) return *newest;
  if (!std::filesystem::is_regular_file(name_or_file)) {
    std::string known;
    for (const auto& s : suites) known += (known.empty() ? "" : ", ") + s.full_name();
    throw Error(name_or_file, "no such suite (built-in: " + known + ") and no such file");
  }
  return parse_suite(read_text_file(name_or_file, kMaxConfigFileBytes), name_or_file);
}

}  // namespace alvinn::drive
