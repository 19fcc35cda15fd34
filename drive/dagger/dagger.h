#pragma once
// The DAgger experiment (Ross, Gordon & Bagnell 2011) on the camera task, run inside a run
// folder that doubles as its checkpoint. Iteration 0: the expert drives, the learner is
// trained (behaviour cloning). Iteration i: the beta_i mixture of expert and learner drives,
// the expert labels every visited frame, the aggregate of all iterations retrains the
// learner, which is then evaluated with beta = 0 on validation episodes (training scenarios,
// other seeds) and on held-out scenarios. Then the baselines (BC, BC with recovery views)
// are trained on as many expert labels, and the ALVINN MLP on the final aggregate.
//
// Run folder (every file written atomically; a step is done when its output exists):
//   config.toml                      the experiment (dagger_config.h)
//   scenarios/                       built networks of the scenarios
//   iter_NN/data/                    the iteration's episodes + manifest.json
//   iter_NN/model.alv, train.json    the learner after training on iterations 0..NN
//   iter_NN/validation.json, heldout.json   evaluations with beta = 0
//   iter_NN/metrics.json             the iteration's summary (written last)
//   bc/, bc_recovery/, mlp/          baselines: data/, model.alv, train.json, *.json
//   best.alv                         the learner of the iteration best on validation
//   summary.json                     the final table (the run is finished when it exists)

#include <filesystem>
#include <string>
#include <vector>

#include "drive/dagger/dagger_config.h"
#include "drive/dagger/dagger_steps.h"

namespace alvinn::drive {

// The summary of one DAgger iteration (iter_NN/metrics.json).
struct IterationMetrics {
  int iteration = 0;
  double beta = 1;
  std::size_t new_labels = 0;    // frames recorded in this iteration
  std::size_t total_labels = 0;  // frames of iterations 0..i (the aggregate)
  double disagreement = 0;       // share of learner-driven new frames off by > 1 bin
  TrainSummary train;
  EvalSummary validation, heldout;
  std::string stop_reason;  // non-empty when the loop stopped after this iteration
};

// One row of the final table.
struct PolicyResult {
  std::string name;        // "BC", "BC + recovery", "DAgger CNN", "ALVINN MLP"
  std::string model;       // path relative to the run folder
  std::size_t labels = 0;  // expert labels it was trained on (frames + recovery views)
  EvalSummary validation, heldout;
};

// The finished experiment (summary.json plus the per-iteration metrics).
struct DaggerSummary {
  std::vector<IterationMetrics> iterations;
  int best_iteration = 0;
  std::vector<PolicyResult> policies;
  double seconds = 0;  // [s] wall time of the last (possibly resumed) invocation
};

// Runs the experiment in `run_dir`, continuing from whatever completed steps it holds
// (the folder must hold config.toml equal to `config`; see prepare_run_dir). Progress on
// stderr. Throws alvinn::Error on bad input; an interrupted run is resumed by calling again.
DaggerSummary run_dagger(const DaggerConfig& config, const std::filesystem::path& run_dir);

// Creates `run_dir` with config.toml for a new run. Throws alvinn::Error when the folder
// already holds a run (config.toml present) or cannot be created.
void prepare_run_dir(const DaggerConfig& config, const std::filesystem::path& run_dir);

// True when `run_dir` holds a finished run (summary.json).
bool run_is_finished(const std::filesystem::path& run_dir);

// Reads a finished run's summary and iteration metrics. Throws alvinn::Error naming the file.
DaggerSummary read_dagger_summary(const std::filesystem::path& run_dir);

}  // namespace alvinn::drive
