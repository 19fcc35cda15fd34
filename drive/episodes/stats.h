#pragma once
// Episode results as JSON (the worker-to-parent wire format and DIR/stats.json), aggregate
// metrics over a run, and the ego trajectory files (CSV, SUMO FCD XML).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "common/output_files.h"
#include "common/problems.h"
#include "drive/episodes/episode_runner.h"

namespace alvinn::drive {

// What became of one episode of a run (possibly after a retry).
struct EpisodeOutcome {
  int index = 0;
  std::uint64_t seed = 0;
  bool ok = false;   // a result is present
  int attempts = 0;  // worker processes used (1 or 2)
  std::vector<std::string>
      failures;          // why earlier attempts died, e.g. "killed by signal 9 (Killed)"
  EpisodeResult result;  // valid when ok
};

// EpisodeMetrics as JSON: the raw sums and the derived figures (km, interventions/km,
// autonomy, means), the one format of stats.json, DAgger metrics and leaderboard results.
// from_json reads the raw sums and recomputes the rest; the traffic sums are optional (files
// written before they existed); throws nlohmann::json::exception on missing or mistyped keys.
nlohmann::json metrics_to_json(const EpisodeMetrics& m);
EpisodeMetrics metrics_from_json(const nlohmann::json& j);

// EpisodeMetrics from JSON of unknown origin (a results file): every raw field present, a
// number of its kind (counts whole), finite, in its range (nothing negative; expert_steps at
// most steps), each problem added as "WHERE.FIELD: VALUE ..." to `problems`; fields with a
// problem keep their defaults. Never throws.
EpisodeMetrics metrics_from_json_checked(const nlohmann::json& j, const std::string& where,
                                         Problems& problems);

// True when two metrics are the same bit for bit (every raw field; doubles compared as bits).
// The infraction and ending fields are compared only when `a` has them (a.episodes > 0):
// results files written before them, read back, have none.
bool same_metrics(const EpisodeMetrics& a, const EpisodeMetrics& b);
// The infraction and ending fields alone, bit for bit.
bool same_infractions(const EpisodeMetrics& a, const EpisodeMetrics& b);

// Reads a JSON file. Throws alvinn::Error naming the file when it cannot be read or is not
// JSON.
nlohmann::json read_json_file(const std::filesystem::path& file);

// Where the interventions happened, in words: "turn 3, junction straight 1, lane change 5,
// curve 2, straight road 4" (EpisodeMetrics' places; "" without interventions). When some
// interventions have no place (results written before the places), "; N not placed" follows.
std::string intervention_places_text(const EpisodeMetrics& m);

// Adds episode `m` to the running `total` (sums; maximum offset; minimum leader gap).
void accumulate(EpisodeMetrics& total, const EpisodeMetrics& m);

// Exact round trip (doubles printed with 17 significant digits). from_json throws
// alvinn::Error("worker", ...) on malformed text.
std::string episode_result_to_json(const EpisodeResult& r);
EpisodeResult episode_result_from_json(const std::string& text);

// Sums over the successful episodes (autonomy from the summed interventions and time).
EpisodeMetrics aggregate(const std::vector<EpisodeOutcome>& outcomes);

// An `alvinn drive` run folder (common/output_files.h): stats.json, network.net.xml and
// episode_NNN.csv / episode_NNN.fcd.xml, nothing else.
extern const FolderKind kDriveRunFolder;

// DIR/stats.json contents: run description, per-episode entries and the aggregate.
// Trajectories are not included (they go to their own files).
std::string run_stats_json(const std::string& scenario, const std::string& policy,
                           std::uint64_t seed, int workers,
                           const std::vector<EpisodeOutcome>& outcomes);

// Ego trajectory as CSV (one row per step, header first) and as SUMO FCD XML (front bumper
// x/y, SUMO degrees, as sumo's --fcd-output writes it). Written atomically
// (common/text_file.h); throws alvinn::Error naming the file on I/O failure.
void write_trajectory_csv(const std::vector<TrajectoryPoint>& t, const std::string& path);
void write_trajectory_fcd(const std::vector<TrajectoryPoint>& t, double front_offset_m,
                          const std::string& path);

}  // namespace alvinn::drive
