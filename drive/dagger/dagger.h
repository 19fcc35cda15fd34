#pragma once
// The DAgger experiment (Ross, Gordon & Bagnell 2011) on the camera task, run inside a run
// folder that doubles as its checkpoint. Iteration 0: the expert drives, the learner is
// trained (behaviour cloning). Iteration i: the beta_i mixture of expert and learner drives,
// the expert labels every visited frame, the aggregate of all iterations retrains the
// learner, which is then evaluated with beta = 0 on validation episodes (training scenarios,
// other seeds) and on held-out scenarios. Then the baselines (BC, BC with recovery views)
// are trained on as many expert labels, and the ALVINN MLP on the final aggregate.
//
// The run folder, its paths and its JSON files: run_folder.h.

#include <filesystem>
#include <string>
#include <vector>

#include "drive/dagger/dagger_config.h"
#include "drive/dagger/dagger_steps.h"
#include "drive/dagger/run_folder.h"

namespace alvinn::drive {

// Runs the experiment in `run_dir`, continuing from whatever completed steps it holds
// (the folder must hold config.toml equal to `config`; see RunFolder::create). Progress on
// stderr. Throws alvinn::Error on bad input; an interrupted run is resumed by calling again.
DaggerSummary run_dagger(const DaggerConfig& config, const std::filesystem::path& run_dir);

}  // namespace alvinn::drive
