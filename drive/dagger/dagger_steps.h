#pragma once
// The two steps of a DAgger run besides recording: training a model on dataset folders, and
// evaluating a model with beta = 0 on a set of scenarios (episodes in worker processes).
// Their results go into the run folder (run_folder.h).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/steering_bins.h"
#include "drive/episodes/monitor.h"
#include "drive/episodes/stats.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {

// How to train one model.
struct TrainSpec {
  std::string architecture;  // built-in ("cnn", "mlp:H=5") or description; ignored on warm start
  std::string warm_start;    // model file to continue from ("" = fresh initialisation)
  int epochs = 8;
  int batch = 64;
  int threads = 1;  // training threads (bit-for-bit results for one count)
  double learning_rate = 1e-3;
  std::uint64_t seed = 1;  // initialisation, shuffling and the episode split
  double validation_fraction = 0.2;
  bool include_recovery = false;
  bool balance = false;
  bool balance_commands = false;  // route-command sample weights (datasets::TrainingOptions)
  bool mirror = false;
  bool mirror_turns = true;  // datasets::TrainingOptions::mirror_turns
  // Fit a per-pixel input standardisation on the training frames (fresh models only; a warm
  // start keeps the model's own).
  bool pixel_normalisation = false;
  // Train data-parallel over the process's MPI ranks (common/ranks.h), when it has several.
  bool over_ranks = false;
  // Steering bins of a fresh model (a warm start keeps the model's own).
  BinLayout bins;
};

// What a training produced (also the content of its JSON file).
struct TrainSummary {
  std::size_t train_samples = 0, validation_samples = 0, episodes = 0;
  int best_epoch = 0;
  double val_loss = 0, val_within_one_bin = 0, val_mean_abs_error_per_m = 0;
  double param_change =
      0;               // relative L2 change of the parameters against the warm start (0 if none)
  double seconds = 0;  // [s] wall time of the training
};

// Trains on every counted episode of `data` and writes `model_out` (atomically).
// Deterministic given its inputs (spec.threads fixed shards, seeded). Progress lines on stderr start
// with `label`. Throws alvinn::Error on bad data or spec.
TrainSummary train_on_datasets(const std::vector<std::filesystem::path>& data,
                               const TrainSpec& spec, const std::filesystem::path& model_out,
                               const std::string& label);

// Metrics of a policy on one scenario.
struct ScenarioEval {
  std::string scenario;
  std::string set;  // the held-out set it belongs to (dagger_config.h), "" for validation
  std::vector<std::uint64_t> seeds;
  std::vector<EpisodeMetrics> episodes;
  EpisodeMetrics total;
};

// Metrics of a policy on a set of scenarios, plus |lateral offset| over time of the set's
// first episode (for the compounding-errors plot).
struct EvalSummary {
  std::string policy;  // model file name, or "expert"
  std::vector<ScenarioEval> scenarios;
  EpisodeMetrics total;
  std::vector<double> first_time_s, first_offset_m;  // [s], [m] signed
};

// The metrics of one held-out set (or of validation): its scenarios' totals summed, never
// pooled with another set's.
struct SetEval {
  std::string name;                    // "" for scenarios without a set (validation)
  std::vector<std::string> scenarios;  // in evaluation order
  EpisodeMetrics total;
};

// The sets of `e`, in the order their first scenario appears; each scenario in its own
// set's total only.
std::vector<SetEval> per_set(const EvalSummary& e);

// One evaluation set: built scenarios, episodes per scenario, and the seed purpose.
struct EvalSet {
  std::vector<Scenario> scenarios;  // converted (convert_network)
  std::vector<std::string> set_of;  // per scenario, its held-out set's name (empty: none)
  int episodes = 2;
  double length_m = 1000;  // [m]
  int traffic = -1;
  std::uint64_t run_seed = 1;
  std::string purpose = "validation";  // seeds: episode_seed(run_seed, purpose, 0, s, e)
  int workers = 2;
};

// The summary of the outcomes of `set`'s episodes (outcome index = scenario * episodes +
// episode, as evaluate_model numbers them) for `policy`. Throws alvinn::Error(label) when an
// outcome has no result.
EvalSummary summarise_evaluation(const EvalSet& set, const std::vector<EpisodeOutcome>& outcomes,
                                 const std::string& policy, const std::string& label);

// Drives `model_file` ("" = the expert) with beta = 0 on every episode of `set` (worker
// processes). Throws alvinn::Error when an episode fails twice.
EvalSummary evaluate_model(const std::string& model_file, const EvalSet& set,
                           const std::string& label);

}  // namespace alvinn::drive
