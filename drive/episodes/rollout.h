#pragma once
// Data-collection and evaluation episodes as they run inside worker processes (built by
// episode_factory.h), the episode files they record, the dataset folders they fill, and the
// seeds that make every run repeatable.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drive/episodes/episode_factory.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {

// What one rollout does: an episode (its seed is set by run_rollout) and, to record it, the
// episode file to write.
struct RolloutJob {
  EpisodeSpec episode;                // record is set from dataset_dir
  std::filesystem::path dataset_dir;  // record into DIR/file_name ("" = do not record)
  std::string file_name;
  std::string plan;  // written into the episode file (episode_plan; record_episodes sets it)
};

// What a recorded episode is for, as one line of canonical JSON: the scenario (name and
// fingerprint), the seed, who drives (the expert, or a model by its file's hash, with beta),
// the episode's length and traffic, the recovery views and the DAgger iteration. Two
// episodes with the same plan are the same episode (the program is deterministic), so a
// dataset never needs both, and a leftover file is a run's own exactly when its plan is the
// one the run would record. Throws alvinn::Error when the model file cannot be read.
std::string episode_plan(const RolloutJob& job, std::uint64_t seed);

// Runs the job's episode with `seed` in this process (call it inside a worker: it starts
// SUMO and OSMesa). The episode file, when recorded, is written atomically, so it is either
// complete or absent. Throws alvinn::Error on bad input (a missing or bad model file, a
// scenario SUMO refuses).
EpisodeResult run_rollout(RolloutJob job, std::uint64_t seed);

// The seed of one episode: a hash of the run seed, the purpose (e.g. "collect", "eval"),
// the iteration, the scenario and the episode index; in [1, 2^31) (SUMO takes int seeds).
std::uint64_t episode_seed(std::uint64_t run_seed, const std::string& purpose, int iteration,
                           int scenario, int episode);

// One planned recorded episode of a dataset folder.
struct PlannedEpisode {
  std::string file;  // name inside the dataset folder; "" = the next free episode_NNNNNN.h5
  int scenario = 0;  // index into the scenario list of the caller
  std::uint64_t seed = 0;
};

// Records the planned episodes into `dir` with run_in_workers, holding the folder's one
// writer lock (datasets::DatasetWriter) throughout. An episode whose plan (episode_plan) the
// manifest already counts is skipped, under whatever name; a complete file that a killed run
// wrote but had not counted is adopted, under whatever name, when its plan is one wanted; no
// file in the folder is ever deleted or replaced: entries without a name are numbered after
// the highest counted episode_NNNNNN.h5, passing over names taken on disk, and a name the
// caller chose that is taken by another file is refused. The rest are run. Finally the
// manifest is ordered by file name, so the folder's contents do not depend on where a run
// was interrupted. `make_job` returns the job of a plan entry (in the parent, and again in
// the worker). Progress lines go to stderr with `label`. Throws alvinn::Error when another
// process writes the folder, an episode fails twice or reports bad input, a chosen name is
// taken, or the manifest counts a planned name for another plan.
void record_episodes(const std::filesystem::path& dir, const std::vector<PlannedEpisode>& plan,
                     int workers, const std::string& label,
                     const std::function<RolloutJob(const PlannedEpisode&)>& make_job);

}  // namespace alvinn::drive
