#pragma once
// Benchmark suites: a fixed, versioned list of evaluation episodes (scenario, traffic
// density, appearance condition, episode length, seed) plus the scoring coefficients.
// A suite is identified by name, version and the hash of its canonical JSON, so that two
// results files can only be compared when they ran the very same episodes.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace alvinn::drive {

// Penalty factors of the Driving Score (CARLA leaderboard form, see docs/SCORING.md): each
// infraction multiplies the episode's route completion by its factor, once per instance.
struct ScoringCoefficients {
  // Which scoring rules: 1 = standard-v1's (route completion from the distance; collisions,
  // interventions, lane departures); 2 = CARLA's infractions too (route completion stops at
  // the first missed turn; red lights, failures to yield, off-road share).
  int rules = 1;
  double collision = 0.60;       // per collision with a vehicle (CARLA: vehicle collision)
  double intervention = 0.70;    // per safety-driver intervention (CARLA: red light)
  double lane_departure = 0.95;  // per lane departure (body across a lane edge)
  // rules 2 only:
  double red_light = 0.70;      // per red light run (CARLA: red light infraction)
  double yield_failure = 0.70;  // per failure to yield (CARLA 2.0: yield to emergency vehicle)
  // and off-road multiplies by (1 - off-road distance / episode length), CARLA's
  // outside-route-lanes rule (no coefficient).
};

// How the network an episode drives on is obtained.
enum class NetworkKind {
  kBuiltin,    // a built-in scenario by name (drive/scenarios/)
  kGenerated,  // a network made with netgenerate (a "bring your own network" stand-in)
};

// Most episodes a suite may have (its file is refused beyond).
inline constexpr std::size_t kMaxSuiteEpisodes = 100000;

// One evaluation condition: a network, traffic, an appearance and the seeds to run it with.
// Every seed gives one episode.
struct SuiteCondition {
  std::string id;  // unique in the suite, e.g. "oval/dense/clear"
  NetworkKind kind = NetworkKind::kBuiltin;
  std::string scenario;                // kBuiltin: built-in scenario name
  std::string generator;               // kGenerated: "rand" or "grid" (netgenerate mode)
  std::uint64_t net_seed = 1;          // kGenerated: netgenerate --seed
  int traffic_vehicles = 0;            // traffic kept on the network
  std::string traffic_label;           // "nominal", "dense", ... (for the breakdown)
  bool appearance_randomised = false;  // false: the nominal look ("clear")
  double length_m = 1000;              // [m] episode length
  std::vector<std::uint64_t> seeds;    // one episode per seed (SUMO, traffic, appearance)
};

// A whole suite. `version` changes whenever anything that affects the numbers changes.
struct Suite {
  std::string name;  // e.g. "standard"
  int version = 1;
  std::string description;
  ScoringCoefficients scoring;
  // [s] an episode whose ego has not moved for this long ends `stuck` (0 = never, v1).
  double stuck_s = 0;
  std::vector<SuiteCondition> conditions;

  // "standard-v1".
  std::string full_name() const { return name + "-v" + std::to_string(version); }
  // Number of episodes (sum of the conditions' seeds).
  int episode_count() const;
};

// One episode of a suite, flattened in run order (conditions in order, seeds in order).
struct SuiteEpisode {
  int index = 0;
  int condition = 0;  // index into Suite::conditions
  std::uint64_t seed = 0;
};

// The suite's episodes in run order.
std::vector<SuiteEpisode> suite_episodes(const Suite& suite);

// Canonical JSON of the suite (sorted keys, compact): the text that is hashed.
std::string suite_canonical_json(const Suite& suite);

// FNV-1a 64 (common/hash.h) of the canonical JSON as 16 lower-case hex digits.
std::string suite_hash(const Suite& suite);

// The suites that ship with the program: "standard-v2" (the benchmark: v1's conditions plus a
// netgenerate grid, scored with CARLA's infractions), "standard-v1" (kept, and scored as it
// always was), "test-tiny-v1" and "test-tiny-v2" (two short episodes, for tests).
std::vector<Suite> builtin_suites();

// Parses and validates a suite from JSON text (the canonical form or any equivalent JSON);
// `file` names the source in errors. Throws alvinn::Error listing every problem at once.
Suite parse_suite(std::string_view json_text, const std::string& file);

// A built-in suite by full name ("standard-v1") or by name ("standard", the newest
// version), or a suite JSON file path. Throws alvinn::Error for an unknown name or a bad file.
Suite resolve_suite(const std::string& name_or_file);

}  // namespace alvinn::drive
