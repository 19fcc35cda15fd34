#include "nets/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>

#include "common/error.h"
#include "common/ranks.h"
#include "nets/data_parallel.h"
#include "nets/losses.h"
#include "nets/thread_pool.h"

namespace alvinn::nets {
namespace {

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Buffers of one shard of a batch, sized once.
struct BatchBuffers {
  BatchBuffers(const Model& m, int batch)
      : frames(static_cast<std::size_t>(batch) * m.input.shape().size()),
        curvature(batch),
        weights(batch),
        targets(static_cast<std::size_t>(batch) * head_outputs(m.head, m.bins)),
        indices(batch) {}
  std::vector<std::uint8_t> frames;
  std::vector<float> curvature, weights, targets;
  std::vector<std::size_t> indices;  // of an evaluation's samples
  double loss = 0;                   // the shard's share of its batch's mean loss
};

// One BatchBuffers per shard of dp.
std::vector<BatchBuffers> shard_buffers(const Model& m, DataParallel& dp) {
  std::vector<BatchBuffers> b;
  b.reserve(static_cast<std::size_t>(dp.shards()));
  for (int s = 0; s < dp.shards(); ++s) b.emplace_back(m, dp.workspace(s).capacity());
  return b;
}

// The shards' losses of a batch of n summed in shard order: the batch's mean loss.
double batch_loss(DataParallel& dp, const std::vector<BatchBuffers>& b, int n) {
  double loss = 0;
  bool started = false;
  for (int s = 0; s < dp.shards(); ++s) {
    if (dp.range(n, s).count == 0) continue;
    const double share = b[static_cast<std::size_t>(s)].loss;
    loss = started ? loss + share : share;
    started = true;
  }
  return loss;
}

// Loss of the model's head for the n samples in ws (targets from the curvatures), as a share
// of the mean over a batch of `batch_n` samples (ws holds some of them); writes the output
// gradient when `with_grad`.
double head_loss(Model& m, Workspace& ws, BatchBuffers& b, int n, bool with_grad, int batch_n) {
  const int k = head_outputs(m.head, m.bins);
  Tensor* grad = with_grad ? &ws.output_grad() : nullptr;
  if (m.head == HeadKind::kBins) {
    for (int s = 0; s < n; ++s) {
      encode_bins(m.bins, b.curvature[s],
                  std::span<float>(b.targets.data() + static_cast<std::size_t>(s) * k, k));
    }
    return softmax_cross_entropy(ws.output(), b.targets.data(), grad, b.weights.data(), batch_n);
  }
  // Regression and Gaussian heads predict curvature in units of κmax.
  for (int s = 0; s < n; ++s) b.targets[s] = b.curvature[s] / m.bins.kappa_max_per_m;
  if (m.head == HeadKind::kRegression) {
    return mean_squared_error(ws.output(), b.targets.data(), grad, b.weights.data(), batch_n);
  }
  return gaussian_nll(ws.output(), b.targets.data(), grad, b.weights.data(), batch_n);
}

void check_shapes(const Model& m, const TrainingSet& set, const char* what) {
  if (set.frame_shape() != m.input.shape()) {
    throw Error(what, "frames are " + set.frame_shape().str() + " but the model takes " +
                          m.input.shape().str());
  }
}

// Accumulates metrics over batches.
struct MetricSum {
  double loss = 0, within = 0, abs_err = 0, weight = 0;
  std::size_t n = 0;
  // The per-sample metrics of one shard of a batch (its loss is added by the caller).
  void add_shard(Model& m, const Workspace& ws, const BatchBuffers& b, int count,
                 BinDecode decode) {
    const int k = head_outputs(m.head, m.bins);
    for (int s = 0; s < count; ++s) {
      const float pred = decode_curvature(m.head, m.bins,
                                          std::span<const float>(ws.output().sample(s), k), decode);
      const float truth = b.curvature[s];
      within += std::abs(m.bins.nearest_bin(pred) - m.bins.nearest_bin(truth)) <= 1 ? 1.0 : 0.0;
      abs_err += std::abs(pred - truth);
    }
    n += count;
  }
  Metrics result() const {
    Metrics r;
    r.samples = n;
    if (n == 0) return r;
    r.loss = loss / n;
    r.within_one_bin = within / n;
    r.mean_abs_error_per_m = abs_err / n;
    return r;
  }
};

// The metric sums of m on the batches [first_batch, end_batch) of set (batches of
// dp.capacity(), each cut into dp's shards); the sums run in sample order, so they depend on
// the shard count only through the loss's rounding.
MetricSum sum_metrics(Model& m, const TrainingSet& set, DataParallel& dp,
                      std::vector<BatchBuffers>& bufs, BinDecode decode, std::size_t first_batch,
                      std::size_t end_batch) {
  MetricSum sum;
  const int batch = dp.capacity();
  std::size_t start = first_batch * static_cast<std::size_t>(batch);
  const std::size_t end = std::min(set.size(), end_batch * static_cast<std::size_t>(batch));
  int n = 0;
  auto pass = [&](int s) {
    const DataParallel::Range r = dp.range(n, s);
    if (r.count == 0) return;
    BatchBuffers& b = bufs[static_cast<std::size_t>(s)];
    Workspace& ws = dp.workspace(s);
    std::iota(b.indices.begin(), b.indices.begin() + r.count, start + r.first);
    set.fill(std::span<const std::size_t>(b.indices.data(), r.count), b.frames.data(),
             b.curvature.data(), b.weights.data());
    if (m.net.condition_categories() > 0) {
      set.fill_conditions(std::span<const std::size_t>(b.indices.data(), r.count),
                          ws.condition().data());
      default_unknown_categories(ws.condition().data(), r.count, m.net.condition_categories());
    }
    normalise_frames(m.input, b.frames.data(), r.count, ws.input());
    m.net.forward(ws);
    b.loss = head_loss(m, ws, b, r.count, false, n);
  };
  for (; start < end; start += batch) {
    n = static_cast<int>(std::min<std::size_t>(batch, set.size() - start));
    dp.for_each_shard(pass);
    sum.loss += batch_loss(dp, bufs, n) * n;
    for (int s = 0; s < dp.shards(); ++s) {
      const int count = dp.range(n, s).count;
      if (count > 0)
        sum.add_shard(m, dp.workspace(s), bufs[static_cast<std::size_t>(s)], count, decode);
    }
  }
  return sum;
}

// Metrics of m on all of set (sum_metrics of every batch).
Metrics evaluate_with(Model& m, const TrainingSet& set, DataParallel& dp,
                      std::vector<BatchBuffers>& bufs, BinDecode decode) {
  const std::size_t batches = (set.size() + dp.capacity() - 1) / dp.capacity();
  return sum_metrics(m, set, dp, bufs, decode, 0, batches).result();
}

// Metrics of m on set split over the ranks: rank r evaluates the batches
// [r·B/R, (r+1)·B/R) of the B batches, the ranks' sums are gathered and added in rank order,
// so every rank gets the same bits, for a given number of ranks and threads.
Metrics evaluate_over_ranks(Model& m, const TrainingSet& set, DataParallel& dp,
                            std::vector<BatchBuffers>& bufs, BinDecode decode, Ranks& ranks) {
  const std::size_t batches = (set.size() + dp.capacity() - 1) / dp.capacity();
  const auto n_ranks = static_cast<std::size_t>(ranks.size());
  const auto r = static_cast<std::size_t>(ranks.rank());
  const MetricSum mine =
      sum_metrics(m, set, dp, bufs, decode, batches * r / n_ranks, batches * (r + 1) / n_ranks);
  constexpr int kFields = 5;
  const double send[kFields] = {mine.loss, mine.within, mine.abs_err, mine.weight,
                                static_cast<double>(mine.n)};
  std::vector<double> all(n_ranks * kFields);
  ranks.all_gather_fixed(send, sizeof send, all.data());
  MetricSum sum;
  for (std::size_t k = 0; k < n_ranks; ++k) {
    const double* f = all.data() + k * kFields;
    sum.loss += f[0];
    sum.within += f[1];
    sum.abs_err += f[2];
    sum.weight += f[3];
    sum.n += static_cast<std::size_t>(f[4]);
  }
  return sum.result();
}

}  // namespace

void shuffle_indices(std::vector<std::size_t>& v, std::uint64_t& rng_state) {
  for (std::size_t i = v.size(); i > 1; --i) {
    // Multiply-shift maps 64 random bits onto [0, i) without a modulo bias worth noting.
    const std::size_t j =
        static_cast<std::size_t>((static_cast<unsigned __int128>(splitmix(rng_state)) * i) >> 64);
    std::swap(v[i - 1], v[j]);
  }
}

std::vector<std::string> validate_train_config(const TrainConfig& c) {
  std::vector<std::string> p = validate_optimizer_config(c.optimizer);
  if (c.epochs < 1) p.push_back("epochs must be ≥ 1");
  if (c.batch < 1 || c.batch > 65536) p.push_back("batch must be in 1..65536");
  if (!(c.validation_fraction >= 0.0 && c.validation_fraction < 1.0))
    p.push_back("validation fraction must be in [0, 1)");
  if (c.patience < 0) p.push_back("patience must be ≥ 0");
  if (c.threads < 1 || c.threads > 256) p.push_back("threads must be in 1..256");
  return p;
}

Metrics evaluate(Model& model, const TrainingSet& set, int batch, BinDecode decode) {
  ALVINN_CHECK(batch >= 1);
  check_shapes(model, set, "evaluation set");
  DataParallel dp(model.net, batch, active_isa(), nullptr);
  std::vector<BatchBuffers> bufs = shard_buffers(model, dp);
  return evaluate_with(model, set, dp, bufs, decode);
}

TrainResult train(Model& model, const TrainingSet& train_set, const TrainingSet* validation,
                  const TrainConfig& config,
                  const std::function<void(const EpochReport&)>& progress) {
  const auto problems = validate_train_config(config);
  if (!problems.empty()) {
    std::string msg;
    for (const auto& s : problems) msg += (msg.empty() ? "" : "; ") + s;
    throw Error("training config", msg);
  }
  check_shapes(model, train_set, "training set");
  if (validation != nullptr) check_shapes(model, *validation, "validation set");
  // This run's own threads: nothing it does changes another run's (nets/thread_pool.h).
  ThreadPool pool(config.threads);

  // Split off a validation set when none was given (seeded, disjoint).
  std::uint64_t rng = config.seed;
  std::vector<std::size_t> all(train_set.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<std::size_t> train_idx = all;
  std::unique_ptr<SubsetTrainingSet> split_val;
  if (validation == nullptr && config.validation_fraction > 0.0) {
    shuffle_indices(all, rng);
    const auto n_val =
        static_cast<std::size_t>(std::llround(all.size() * config.validation_fraction));
    split_val = std::make_unique<SubsetTrainingSet>(
        train_set, std::vector<std::size_t>(all.begin(), all.begin() + n_val));
    train_idx.assign(all.begin() + n_val, all.end());
    validation = split_val.get();
  }
  if (train_idx.empty()) throw Error("training set", "no training samples");
  const bool have_val = validation != nullptr && validation->size() > 0;

  const int batch = config.batch;
  // Across ranks each rank a fixed part of every batch (TrainConfig::ranks), its part cut
  // into the threads' shards; alone the part is the whole batch.
  Ranks* ranks = config.ranks != nullptr && config.ranks->size() > 1 ? config.ranks : nullptr;
  const int n_ranks = ranks ? ranks->size() : 1, my_rank = ranks ? ranks->rank() : 0;
  const auto rank_part = [&](int n) {
    const int first = static_cast<int>(static_cast<long long>(n) * my_rank / n_ranks);
    const int end = static_cast<int>(static_cast<long long>(n) * (my_rank + 1) / n_ranks);
    return DataParallel::Range{first, end - first};
  };
  // Each thread a fixed shard of every batch (nets/data_parallel.h).
  DataParallel dp(model.net, ranks ? (batch + n_ranks - 1) / n_ranks : batch, active_isa(), &pool);
  std::vector<BatchBuffers> bufs = shard_buffers(model, dp);
  // Validation split over the ranks by the single process's batches (evaluate_over_ranks).
  std::unique_ptr<DataParallel> val_dp;
  std::vector<BatchBuffers> val_bufs;
  if (ranks) {
    val_dp = std::make_unique<DataParallel>(model.net, batch, active_isa(), &pool);
    val_bufs = shard_buffers(model, *val_dp);
  }
  std::vector<float> total_grad(ranks ? model.net.param_count() : 0);
  // The per-step exchange, sized once: this rank's loss share (a double's bytes in two
  // floats) and gradient, and every rank's, in rank order.
  const std::size_t exchange_floats = ranks ? 2 + total_grad.size() : 0;
  std::vector<float> exchange_mine(exchange_floats),
      exchange_all(exchange_floats * static_cast<std::size_t>(n_ranks));
  Optimizer opt(config.optimizer, model.net.param_count());
  std::vector<float> best_params(model.net.params().begin(), model.net.params().end());

  TrainResult result;
  double best_loss = INFINITY;
  int since_best = 0;
  for (int epoch = 0; epoch < config.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    const float lr = scheduled_learning_rate(config.optimizer, epoch);
    shuffle_indices(train_idx, rng);
    double loss_sum = 0;
    std::size_t seen = 0;
    std::size_t start = 0;
    int n = 0;
    DataParallel::Range part;  // this rank's part of the batch
    // One shard's forward and backward; the head's gradient is divided by the whole batch
    // so that the shards' (and the ranks') gradients add up to the batch's.
    auto pass = [&](int s) {
      const DataParallel::Range r = dp.range(part.count, s);
      if (r.count == 0) return;
      BatchBuffers& b = bufs[static_cast<std::size_t>(s)];
      Workspace& ws = dp.workspace(s);
      const std::span<const std::size_t> rows(train_idx.data() + start + part.first + r.first,
                                              r.count);
      train_set.fill(rows, b.frames.data(), b.curvature.data(), b.weights.data());
      if (model.net.condition_categories() > 0) {
        train_set.fill_conditions(rows, ws.condition().data());
        default_unknown_categories(ws.condition().data(), r.count,
                                   model.net.condition_categories());
      }
      normalise_frames(model.input, b.frames.data(), r.count, ws.input());
      model.net.forward(ws);
      b.loss = head_loss(model, ws, b, r.count, true, n);
      model.net.backward(ws);
    };
    for (; start < train_idx.size(); start += batch) {
      n = static_cast<int>(std::min<std::size_t>(batch, train_idx.size() - start));
      part = rank_part(n);
      dp.for_each_shard(pass);
      seen += n;
      if (!ranks) {
        loss_sum += batch_loss(dp, bufs, n) * n;
        dp.step(n, opt, model.net.params(), lr);
        continue;
      }
      // Each rank's loss share and gradient, gathered; summed in rank order (a fixed order,
      // unlike MPI_Allreduce's), skipping ranks without samples, as the shards do.
      const double my_loss = part.count > 0 ? batch_loss(dp, bufs, part.count) : 0.0;
      const std::span<const float> g = dp.summed_grads(part.count);
      ALVINN_CHECK(g.size() == total_grad.size());
      std::memcpy(exchange_mine.data(), &my_loss, sizeof my_loss);
      std::copy(g.begin(), g.end(), exchange_mine.begin() + 2);
      const std::size_t bytes = exchange_floats * sizeof(float);
      const auto t_exchange = std::chrono::steady_clock::now();
      ranks->all_gather_fixed(exchange_mine.data(), bytes, exchange_all.data());
      rank_traffic().gradient_exchange_ns +=
          static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                         std::chrono::steady_clock::now() - t_exchange)
                                         .count());
      double loss = 0;
      bool started = false;
      for (int r = 0; r < n_ranks; ++r) {
        const float* m = exchange_all.data() + static_cast<std::size_t>(r) * exchange_floats;
        const long long first = static_cast<long long>(n) * r / n_ranks;
        if (static_cast<long long>(n) * (r + 1) / n_ranks == first) continue;
        double l = 0;
        std::memcpy(&l, m, sizeof l);
        if (!started) {
          loss = l;
          std::copy(m + 2, m + exchange_floats, total_grad.begin());
          started = true;
        } else {
          loss += l;
          const float* h = m + 2;
          for (std::size_t i = 0; i < total_grad.size(); ++i) total_grad[i] += h[i];
        }
      }
      rank_traffic().gradient_bytes += bytes * 2 * static_cast<std::size_t>(n_ranks - 1);
      ++rank_traffic().gradient_steps;
      loss_sum += loss * n;
      opt.step(model.net.params(), total_grad, lr);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EpochReport rep;
    rep.epoch = epoch + 1;
    rep.learning_rate = lr;
    rep.train_loss = loss_sum / seen;
    rep.samples_per_s = seconds > 0 ? seen / seconds : 0;
    if (have_val && !ranks) {
      rep.validation = evaluate_with(model, *validation, dp, bufs, config.decode);
    } else if (have_val) {
      const auto t_val = std::chrono::steady_clock::now();
      rep.validation =
          evaluate_over_ranks(model, *validation, *val_dp, val_bufs, config.decode, *ranks);
      rank_traffic().validation_ns +=
          static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                         std::chrono::steady_clock::now() - t_val)
                                         .count());
    }
    // Without validation the last epoch counts as the best.
    const double score = have_val ? rep.validation.loss : -epoch;
    if (score < best_loss) {
      best_loss = score;
      since_best = 0;
      rep.best = true;
      result.best_epoch = rep.epoch;
      result.best = rep.validation;
      std::copy(model.net.params().begin(), model.net.params().end(), best_params.begin());
    } else {
      ++since_best;
    }
    result.epochs.push_back(rep);
    if (progress) progress(rep);
    if (have_val && config.patience > 0 && since_best >= config.patience) {
      result.stopped_early = epoch + 1 < config.epochs;
      break;
    }
  }
  std::copy(best_params.begin(), best_params.end(), model.net.params().begin());
  return result;
}

}  // namespace alvinn::nets
