#pragma once
// Training: mini-batch gradient descent of a Model on a TrainingSet, with seeded
// shuffling, a validation split, metrics, early stopping and progress reports; keeps the
// weights that were best on validation.

#include <cstdint>
#include <functional>
#include <vector>

#include "nets/model.h"
#include "nets/optimizer.h"
#include "nets/training_set.h"

namespace alvinn {
class Ranks;
}

namespace alvinn::nets {

// Settings of one training run (validated by validate_train_config).
struct TrainConfig {
  int epochs = 30;
  int batch = 64;  // samples per step
  OptimizerConfig optimizer;
  std::uint64_t seed = 1;  // shuffling and the validation split
  // Share of the training set held out when no explicit validation set is given, [0, 1).
  double validation_fraction = 0.2;
  int patience = 0;  // stop after this many epochs without improvement; 0 = off
  int threads = 1;   // threads of this run's own pool: shards of each batch
  // Processes that train this model together (common/ranks.h; null or one rank = alone):
  // every rank calls train with the same model, sets and config; rank r takes the fixed part
  // [r·n/R, (r+1)·n/R) of every batch of n (cut again into the threads' shards), the ranks'
  // gradients are gathered and summed in rank order, and every rank takes the same step, so
  // all ranks hold the same model, bit for bit, for a given number of ranks and threads.
  // The per-epoch validation is split too: rank r evaluates the fixed part [r·B/R, (r+1)·B/R)
  // of its B batches, and the parts' sums are gathered and added in rank order.
  Ranks* ranks = nullptr;
  BinDecode decode = kDefaultBinDecode;  // how bin outputs become curvatures in metrics
};

// Every problem of a config (empty when valid).
std::vector<std::string> validate_train_config(const TrainConfig& c);

// Quality of a model on a set.
struct Metrics {
  double loss = 0;                  // mean head loss (weighted as the set says)
  double within_one_bin = 0;        // share with |bin(pred) − bin(label)| ≤ 1, in [0, 1]
  double mean_abs_error_per_m = 0;  // mean |κ_pred − κ_label| [1/m]
  std::size_t samples = 0;
};

// One line of progress.
struct EpochReport {
  int epoch = 0;  // 1-based
  float learning_rate = 0;
  double train_loss = 0;     // mean over the epoch's batches
  Metrics validation;        // samples == 0 when there is no validation set
  double samples_per_s = 0;  // training throughput of the epoch
  bool best = false;         // the best so far on validation (restored at the end)
};

struct TrainResult {
  std::vector<EpochReport> epochs;
  int best_epoch = 0;  // 1-based; the model holds this epoch's weights
  Metrics best;
  bool stopped_early = false;
};

// Trains model in place, on the process's backend (nets/isa.h) and a pool of config.threads
// threads of its own, so runs on several threads of one process do not interfere. Each
// thread takes a fixed shard of every batch (nets/data_parallel.h), so results are
// bit-for-bit reproducible for one backend and thread count (never dependent on timing);
// other thread counts give the same gradients up to float rounding. validation may be null:
// then validation_fraction of `train` is held out (seeded); pass the datasets module's
// by-episode split explicitly instead. progress is called after each epoch. Throws
// alvinn::Error for a bad config, a bad ALVINN_ISA or when the set's frame shape is not the
// model's input.
TrainResult train(Model& model, const TrainingSet& train, const TrainingSet* validation,
                  const TrainConfig& config,
                  const std::function<void(const EpochReport&)>& progress = {});

// Evaluates model on every sample of set in batches of `batch`, on the calling thread.
Metrics evaluate(Model& model, const TrainingSet& set, int batch = 256,
                 BinDecode decode = kDefaultBinDecode);

// Seeded Fisher–Yates shuffle with a portable index draw (same order everywhere).
void shuffle_indices(std::vector<std::size_t>& v, std::uint64_t& rng_state);

}  // namespace alvinn::nets
