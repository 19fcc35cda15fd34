#pragma once
// The settings of one DAgger experiment (`alvinn dagger --config FILE`): which scenarios
// train and which are held out, episodes per iteration, the beta schedule, training,
// recovery views and baselines. TOML, validated with every problem reported at once; the
// built-in default (default_dagger_config_text) is the experiment `alvinn dagger` runs.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drive/drivers/recovery.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {

// How the probability that the expert drives changes with the iteration i (0-based).
enum class BetaKind {
  kIndicator,    // beta = 1 at i = 0, else 0 (Ross et al.'s best schedule)
  kExponential,  // beta = p^i
  kLinear,       // beta = max(0, 1 - i / iterations_to_zero)
};

// A beta schedule.
struct BetaSchedule {
  BetaKind kind = BetaKind::kIndicator;
  double p = 0.5;              // base of the exponential schedule, in (0, 1)
  int iterations_to_zero = 4;  // the linear schedule reaches 0 at this iteration
};

// Beta of iteration i (0-based); always 1 at i = 0.
double beta_at(const BetaSchedule& s, int iteration);

// "indicator", "exponential", "linear".
const char* beta_kind_name(BetaKind k);

// A named set of held-out scenarios, evaluated and reported on its own (never pooled with
// another set). In the config file an array of tables, in this order:
//   [[heldout]]
//   name = "seeds"
//   scenarios = ["grid:101", "random:101"]
struct HeldoutSet {
  std::string name;
  std::vector<std::string> scenarios;
};

// docs/HELDOUT.md's sets, chosen before any result: "track" (boulevard), "seeds" (grid and
// random networks of seeds 101-105) and "family" (spider networks, a family never trained on).
std::vector<HeldoutSet> default_heldout_sets();

// One DAgger experiment.
struct DaggerConfig {
  std::uint64_t seed = 1;  // base of every episode seed, the split and the initialisation
  int workers = 2;         // episode worker processes

  // Built-in names or TOML files, each optionally with ":lane=N" (world/scenario.h).
  // By default docs/HELDOUT.md's training set: both lanes of the two-lane oval (the right
  // lane alone always has a solid edge line on its right, and a network that only ever saw
  // that does not recognise a lane between two dashed lines, boulevard's middle lane),
  // country, town, and generated junction networks of seeds 1-6 (grid and random).
  std::vector<std::string> train_scenarios = {
      "oval",     "oval:lane=1", "country",  "town",     "grid:1",   "grid:2",
      "grid:3",   "grid:4",      "grid:5",   "grid:6",   "random:1", "random:2",
      "random:3", "random:4",    "random:5", "random:6"};
  // The held-out sets ([[heldout]] tables). With none (and no heldout_scenarios), the
  // held-out evaluation drives the training scenarios on fresh seeds.
  std::vector<HeldoutSet> heldout_sets = default_heldout_sets();
  // The older form, `[scenarios] heldout = [...]`: when not empty, one set named "heldout"
  // that replaces heldout_sets (a file giving it non-empty together with [[heldout]] is
  // an error). A file with `[scenarios] heldout` and no [[heldout]] has no other sets.
  std::vector<std::string> heldout_scenarios;
  // Per training scenario: 2 since the lane-change commands (measured against 1 on validation:
  // README "How the default was chosen").
  int episodes_per_iteration = 2;
  double episode_length_m = 800;   // [m] of each training episode
  int eval_episodes = 2;           // per scenario, for validation and for held-out evaluation
  double eval_length_m = 800;      // [m] of each evaluation episode
  int traffic_vehicles = -1;    // overrides the scenarios' traffic when >= 0

  int iterations = 4;  // maximum number of DAgger iterations, iteration 0 included
  BetaSchedule beta;
  bool warm_start = true;  // retrain from the previous model (else from scratch)
  // Early stop: when the learner disagrees (by more than one bin) with the expert on fewer
  // than this share of the new frames, the new data no longer differs. 0 = off.
  double stop_disagreement = 0.0;
  // Early stop: when the relative L2 change of the parameters falls below this. 0 = off.
  double stop_param_change = 0.0;

  // Architecture of the DAgger learner (nets/arch.h): by default the CNN with the route
  // command (the lane changes' included) concatenated into its dense layers (cnn:K=6: 1.41
  // int/km on validation against cnn:B=6's 2.46 in the full experiment; README).
  std::string learner = "cnn:K=6";
  // Steering bins of the labels and of every fresh model: a name of bin_layout_named
  // (common/steering_bins.h): "default" (30 uniform bins to ±0.03 1/m), "junction" (40 warped
  // bins to ±0.125 1/m) or "turns" (46 warped bins to ±0.2 1/m, the car's turning limit).
  // "turns" with mirror_turns off since the turn diagnosis (README "Why junction turns are
  // missed": on validation 0.99 against 1.61 int/km with "junction" and mirrored turns).
  std::string bins = "turns";
  // ALVINN's MLP (5 hidden units) with the route command (the lane changes' included), trained
  // on the final aggregate ("" = none): mlp:K=6,B=6, the command both into the 5 hidden units
  // and choosing one output layer per command (the hidden layer stays 5 units); measured
  // against mlp:K=6 (which had beaten mlp:K=4) in README "How the default was chosen".
  std::string mlp = "mlp:K=6,B=6";
  int epochs = 8;  // training epochs (the first training; warm starts too)
  int mlp_epochs = 30;
  int batch = 64;
  // Training threads (fixed shards of every batch, nets/trainer.h): the models are the same
  // bit for bit for one thread count and backend, so it is a fixed number, never the
  // machine's core count.
  int train_threads = 2;
  double learning_rate = 1e-3;
  double mlp_learning_rate = 3e-3;
  double validation_fraction = 0.2;  // share of episodes held out of training (by episode)
  bool balance = false;              // inverse bin-frequency sample weights
  // Route-command sample weights: every command the same total weight (Codevilla et al.;
  // datasets::TrainingOptions::balance_commands).
  bool balance_commands = false;
  // Add left-right mirrored copies (a left curve seen as a right one; the dashed line on the
  // other side).
  bool mirror = true;
  // With mirror: mirror the junction turns' frames too (datasets::TrainingOptions::mirror_turns:
  // a mirrored tight right turn teaches the left-turn command a too tight arc). Off by
  // default, with the turns bins (see bins).
  bool mirror_turns = false;
  // Per-pixel input standardisation (nets/input_normalisation.h) of freshly trained models:
  // for the learner and the baselines, and for ALVINN's MLP.
  bool pixel_normalisation = false;
  bool mlp_pixel_normalisation = true;
  // DAgger rounds of the MLP itself after its training on the final aggregate (0 = none):
  // in each the MLP drives (beta = 0) per_iteration episodes per training scenario on fresh
  // seeds, the expert labels every frame, and the MLP is trained again (fresh) on the
  // aggregate plus all of its own data. The aggregate holds the states the CNN visited, not
  // the states the MLP's own mistakes lead to.
  int mlp_dagger_iterations = 0;
  // Under mpirun -np N > 1: train data-parallel over the ranks (nets::TrainConfig::ranks),
  // each a fixed part of every batch; off: every rank trains the whole batch, and the models
  // are the single process's bit for bit.
  bool train_over_ranks = false;

  RecoveryConfig recovery;
  bool baseline_bc = true;           // BC on as many expert labels as DAgger's final aggregate
  bool baseline_bc_recovery = true;  // BC with recovery views, same label budget
};

// The held-out sets the experiment evaluates: heldout_scenarios as one set "heldout" when
// given, else heldout_sets (possibly none).
std::vector<HeldoutSet> heldout_sets_of(const DaggerConfig& c);

// The range of a config key ("training.epochs") as the key table declares it, for options
// that mean the same (`alvinn train --epochs`). An unknown key is a bug (ALVINN_CHECK).
const Range& dagger_config_key_range(std::string_view key);

// Parses and validates TOML `text` (`file` names it in errors). Missing keys keep the
// defaults above. Throws alvinn::Error(file, every problem; common/problems.h).
DaggerConfig parse_dagger_config(std::string_view text, const std::string& file);

// Reads and parses a config file; throws alvinn::Error for a missing file or bad content.
DaggerConfig load_dagger_config(const std::string& path);

// Every problem of a config (empty when valid), one sentence each.
std::vector<std::string> dagger_config_problems(const DaggerConfig& c);

// The config as TOML text that parse_dagger_config reads back to the same values (numbers
// in their shortest round-trip form); with `with_help`, each key's help as a comment.
std::string dagger_config_to_toml(const DaggerConfig& c, bool with_help = false);

}  // namespace alvinn::drive
