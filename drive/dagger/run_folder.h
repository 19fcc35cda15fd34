#pragma once
// A DAgger run folder: every path of a run and every JSON file it holds, read and written in
// this one place. The folder doubles as the run's checkpoint: each step's output is written
// atomically (common/text_file.h), and a step is done when its output exists.
//
//   config.toml                      the experiment (dagger_config.h)
//   scenarios/                       built networks of the scenarios
//   iter_NN/data/                    the iteration's episodes + manifest.json
//   iter_NN/model.alv, train.json    the learner after training on iterations 0..NN
//   iter_NN/validation.json, heldout.json   evaluations with beta = 0
//   iter_NN/metrics.json             the iteration's summary (written last)
//   bc/, bc_recovery/, mlp/          baselines: data/, model.alv, train.json, *.json
//   best.alv                         the learner of the iteration best on validation
//   report.md, report.html, dagger_*.png/.svg   the report (tools/report/dagger_report.h)
//   summary.json                     the final table (the run is finished when it exists)

#include <filesystem>
#include <string>
#include <vector>

#include "common/output_files.h"
#include "drive/dagger/dagger_config.h"
#include "drive/dagger/dagger_steps.h"

namespace alvinn::drive {

// A DAgger run folder as an output (common/output_files.h): marked by its config.toml, and
// holding only the entries of the layout above.
extern const FolderKind kDaggerRunFolder;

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

// The files of one trained-and-evaluated policy: a folder with model.alv, train.json,
// validation.json and heldout.json (an iteration's folder, or a baseline's).
struct PolicyFiles {
  std::filesystem::path dir;
  std::filesystem::path model() const { return dir / "model.alv"; }
  std::filesystem::path train() const { return dir / "train.json"; }
  std::filesystem::path validation() const { return dir / "validation.json"; }
  std::filesystem::path heldout() const { return dir / "heldout.json"; }
};

// Paths and JSON of one run folder. Reading throws alvinn::Error naming the file when it is
// missing or malformed; writing throws alvinn::Error naming the file it cannot write.
class RunFolder {
 public:
  // The folder `dir` (nothing is read or created yet).
  explicit RunFolder(std::filesystem::path dir) : dir_(std::move(dir)) {}
  const std::filesystem::path& dir() const { return dir_; }

  // The paths of the layout in the header comment.
  std::filesystem::path config() const { return dir_ / "config.toml"; }
  std::filesystem::path scenarios() const { return dir_ / "scenarios"; }
  // "iter_NN" (two digits at least).
  static std::string iteration_name(int i);
  // iter_NN/, as the policy files of iteration i; its data/ and metrics.json.
  PolicyFiles iteration(int i) const { return {dir_ / iteration_name(i)}; }
  std::filesystem::path data(int i) const { return iteration(i).dir / "data"; }
  std::filesystem::path metrics(int i) const { return iteration(i).dir / "metrics.json"; }
  // bc/, bc_recovery/, mlp/: a baseline's policy files (its data/ inside).
  PolicyFiles baseline(const std::string& name) const { return {dir_ / name}; }
  std::filesystem::path best_model() const { return dir_ / "best.alv"; }
  std::filesystem::path summary() const { return dir_ / "summary.json"; }

  // Creates the folder with config.toml for a new run. Throws alvinn::Error when the folder
  // already holds a run (unless `replace`: then that run is removed whole first), holds
  // anything else, or cannot be created.
  void create(const DaggerConfig& config, bool replace = false) const;
  // True when the run is finished (summary.json exists).
  bool finished() const;
  // Removes what writers killed mid-write left anywhere in the folder.
  void remove_stale_temporaries() const;

  // iter_NN/metrics.json (with the iteration's train and evaluation files).
  bool has_iteration(int i) const;
  IterationMetrics read_iteration(int i) const;
  void write_iteration(const IterationMetrics& m) const;
  // summary.json; reading also reads every iteration and policy it names.
  void write_summary(const DaggerSummary& s) const;
  DaggerSummary read_summary() const;

 private:
  std::filesystem::path dir_;
};

// TrainSummary as JSON (train.json).
void write_train_summary(const std::filesystem::path& file, const TrainSummary& s);
TrainSummary read_train_summary(const std::filesystem::path& file);
// EvalSummary as JSON (validation.json, heldout.json).
void write_eval_summary(const std::filesystem::path& file, const EvalSummary& s);
EvalSummary read_eval_summary(const std::filesystem::path& file);

}  // namespace alvinn::drive
