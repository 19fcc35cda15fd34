// nets::train across ranks (TrainConfig::ranks, issue 18) with an in-process stand-in for MPI:
// R threads, each one "rank" training its own copy of the model, exchanging through a real
// all-gather in memory. Every rank ends with the same bits, runs repeat bit for bit, rank
// counts agree with the single process to rounding, and empty parts (a batch smaller than the
// ranks) are handled.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "common/ranks.h"
#include "nets/synthetic_road.h"
#include "nets/trainer.h"

namespace alvinn::nets {
namespace {

// The ranks of one in-process "run": an all-gather through shared slots and a two-phase
// barrier (deposit, everyone reads, then the slots may be reused).
class SharedExchange {
 public:
  explicit SharedExchange(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}
  std::vector<std::string> all_gather(int rank, const std::string& mine) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !reading_; });
    slots_[static_cast<std::size_t>(rank)] = mine;
    if (++arrived_ == size_) {
      reading_ = true;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return reading_; });
    }
    std::vector<std::string> out = slots_;
    if (--arrived_ == 0) {
      reading_ = false;
      cv_.notify_all();
    }
    return out;
  }
  int size() const { return size_; }

 private:
  int size_;
  std::vector<std::string> slots_;
  std::mutex mu_;
  std::condition_variable cv_;
  int arrived_ = 0;
  bool reading_ = false;
};

class ThreadRank final : public Ranks {
 public:
  ThreadRank(SharedExchange& ex, int rank) : ex_(ex), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return ex_.size(); }
  const std::string& host() const override { return host_; }
  std::vector<std::string> all_gather(const std::string& mine) override {
    return ex_.all_gather(rank_, mine);
  }
  std::string broadcast(const std::string& data) override { return all_gather(data)[0]; }

 private:
  SharedExchange& ex_;
  int rank_;
  std::string host_ = "test";
};

struct RankRuns {
  std::vector<std::vector<float>> params;  // per rank
  std::vector<double> loss;                // last epoch's training loss per rank
};

// Trains a small CNN with `ranks` ranks of `threads` threads each (ranks = 0: alone).
RankRuns train_on_ranks(int ranks, int threads, const TrainingSet& set, OptimizerKind kind) {
  const int n = std::max(ranks, 1);
  SharedExchange ex(n);
  RankRuns out;
  out.params.resize(static_cast<std::size_t>(n));
  out.loss.resize(static_cast<std::size_t>(n));
  auto one = [&](int r) {
    ThreadRank me(ex, r);
    Model m = make_model("in 1x30x32 | conv 5x5 4 s2 relu | fc 30", HeadKind::kBins, BinLayout{},
                         InputSpec{}, 4, "test");
    TrainConfig cfg;
    cfg.epochs = 2;
    cfg.batch = 7;
    cfg.seed = 12;
    cfg.threads = threads;
    cfg.optimizer.kind = kind;
    cfg.optimizer.momentum = 0.0f;
    cfg.optimizer.learning_rate = kind == OptimizerKind::kSgd ? 0.01f : 1e-3f;
    cfg.ranks = ranks > 0 ? &me : nullptr;
    const TrainResult res = train(m, set, nullptr, cfg);
    out.loss[static_cast<std::size_t>(r)] = res.epochs.back().train_loss;
    out.params[static_cast<std::size_t>(r)].assign(m.net.params().begin(), m.net.params().end());
  };
  std::vector<std::thread> ts;
  for (int r = 0; r < n; ++r) ts.emplace_back(one, r);
  for (auto& t : ts) t.join();
  return out;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// 246 samples, 20 % held out: the training part ends in a batch of fewer samples than ranks.
TEST(TrainerRanks, EveryRankHoldsTheSameModelAndRunsRepeat) {
  const auto set = make_synthetic_road(SyntheticRoadConfig{}, 246, 5);
  for (int ranks : {2, 3}) {
    for (int threads : {1, 2}) {
      const RankRuns a = train_on_ranks(ranks, threads, set, OptimizerKind::kAdam);
      const RankRuns b = train_on_ranks(ranks, threads, set, OptimizerKind::kAdam);
      for (int r = 0; r < ranks; ++r) {
        EXPECT_TRUE(same_bits(a.params[r], a.params[0])) << ranks << " ranks, rank " << r;
        EXPECT_TRUE(same_bits(b.params[r], a.params[0])) << ranks << " ranks, rank " << r;
        EXPECT_EQ(a.loss[r], a.loss[0]);
      }
    }
  }
}

// Plain SGD (a part's gradient scaled wrongly would show): 2 and 3 ranks end where the single
// process does, to float rounding, with the same loss.
TEST(TrainerRanks, RankCountsAgreeWithTheSingleProcessToRounding) {
  const auto set = make_synthetic_road(SyntheticRoadConfig{}, 246, 6);
  const RankRuns alone = train_on_ranks(0, 1, set, OptimizerKind::kSgd);
  const std::uint64_t steps_before = rank_traffic().gradient_steps;
  for (int ranks : {2, 3}) {
    const RankRuns many = train_on_ranks(ranks, 1, set, OptimizerKind::kSgd);
    EXPECT_NEAR(many.loss[0], alone.loss[0], 1e-5 * alone.loss[0]) << ranks;
    ASSERT_EQ(many.params[0].size(), alone.params[0].size());
    double moved = 0;
    for (std::size_t i = 0; i < alone.params[0].size(); ++i) {
      const float x = alone.params[0][i], y = many.params[0][i];
      ASSERT_NEAR(y, x, 1e-4 + 1e-4 * std::abs(x)) << ranks << " ranks, parameter " << i;
      moved = std::max(moved, static_cast<double>(std::abs(y - x)));
    }
    std::printf("%d ranks: largest weight difference to one process %.3g\n", ranks, moved);
  }
  EXPECT_GT(rank_traffic().gradient_steps, steps_before);  // the exchanges were counted
}

// A validation set that counts the samples the trainer reads from it (each rank its own).
class CountingSet final : public TrainingSet {
 public:
  explicit CountingSet(const TrainingSet& base) : base_(base) {}
  std::size_t size() const override { return base_.size(); }
  SampleShape frame_shape() const override { return base_.frame_shape(); }
  void fill(std::span<const std::size_t> indices, std::uint8_t* frames, float* curvature_per_m,
            float* weights) const override {
    filled_ += indices.size();
    base_.fill(indices, frames, curvature_per_m, weights);
  }
  void fill_conditions(std::span<const std::size_t> indices,
                       std::int32_t* categories) const override {
    base_.fill_conditions(indices, categories);
  }
  std::size_t filled() const { return filled_; }

 private:
  const TrainingSet& base_;
  mutable std::atomic<std::size_t> filled_{0};
};

struct ValidatedRuns {
  std::vector<std::vector<Metrics>> validation;      // per rank, per epoch
  std::vector<std::size_t> validation_samples_read;  // per rank
};

// Trains with an explicit validation set on `ranks` ranks (0: alone), one thread each.
ValidatedRuns validate_on_ranks(int ranks, const TrainingSet& set, const TrainingSet& val) {
  const int n = std::max(ranks, 1);
  SharedExchange ex(n);
  ValidatedRuns out;
  out.validation.resize(static_cast<std::size_t>(n));
  out.validation_samples_read.resize(static_cast<std::size_t>(n));
  auto one = [&](int r) {
    ThreadRank me(ex, r);
    CountingSet counted(val);
    Model m = make_model("in 1x30x32 | conv 5x5 4 s2 relu | fc 30", HeadKind::kBins, BinLayout{},
                         InputSpec{}, 4, "test");
    TrainConfig cfg;
    cfg.epochs = 2;
    cfg.batch = 7;
    cfg.seed = 3;
    cfg.optimizer.kind = OptimizerKind::kSgd;
    cfg.optimizer.momentum = 0.0f;
    cfg.optimizer.learning_rate = 0.01f;
    cfg.ranks = ranks > 0 ? &me : nullptr;
    const TrainResult res = train(m, set, &counted, cfg);
    for (const EpochReport& e : res.epochs)
      out.validation[static_cast<std::size_t>(r)].push_back(e.validation);
    out.validation_samples_read[static_cast<std::size_t>(r)] = counted.filled();
  };
  std::vector<std::thread> ts;
  for (int r = 0; r < n; ++r) ts.emplace_back(one, r);
  for (auto& t : ts) t.join();
  return out;
}

bool same_metrics_bits(const Metrics& a, const Metrics& b) {
  return std::memcmp(&a.loss, &b.loss, sizeof a.loss) == 0 &&
         std::memcmp(&a.within_one_bin, &b.within_one_bin, sizeof a.within_one_bin) == 0 &&
         std::memcmp(&a.mean_abs_error_per_m, &b.mean_abs_error_per_m,
                     sizeof a.mean_abs_error_per_m) == 0 &&
         a.samples == b.samples;
}

// The per-epoch validation is split over the ranks: each rank reads only its part of the
// validation set (its batches), every rank reports the same metrics, bit for bit and run after
// run, and they agree with the single process's to rounding.
TEST(TrainerRanks, ValidationIsSplitOverTheRanksAndAgreesWithTheSingleProcess) {
  const auto set = make_synthetic_road(SyntheticRoadConfig{}, 160, 7);
  const auto val = make_synthetic_road(SyntheticRoadConfig{}, 95, 8);  // 14 batches of 7
  const ValidatedRuns alone = validate_on_ranks(0, set, val);
  ASSERT_EQ(alone.validation[0].size(), 2u);
  EXPECT_EQ(alone.validation_samples_read[0], 2u * 95u);
  for (int ranks : {2, 3}) {
    const ValidatedRuns a = validate_on_ranks(ranks, set, val);
    const ValidatedRuns b = validate_on_ranks(ranks, set, val);
    std::size_t read = 0;
    for (int r = 0; r < ranks; ++r) {
      // Rank r's batches [r·14/R, (r+1)·14/R), 7 samples each but the last batch's 4.
      const std::size_t first = 14u * r / ranks, end = 14u * (r + 1) / ranks;
      const std::size_t part = std::min<std::size_t>(95, end * 7) - first * 7;
      EXPECT_EQ(a.validation_samples_read[r], 2 * part) << ranks << " ranks, rank " << r;
      read += a.validation_samples_read[r];
      for (std::size_t e = 0; e < 2; ++e) {
        EXPECT_TRUE(same_metrics_bits(a.validation[r][e], a.validation[0][e]))
            << ranks << " ranks, rank " << r;
        EXPECT_TRUE(same_metrics_bits(b.validation[r][e], a.validation[0][e]))
            << ranks << " ranks, rank " << r;
      }
    }
    EXPECT_EQ(read, 2u * 95u) << ranks;
    for (std::size_t e = 0; e < 2; ++e) {
      const Metrics& x = alone.validation[0][e];
      const Metrics& y = a.validation[0][e];
      EXPECT_EQ(y.samples, 95u);
      EXPECT_NEAR(y.loss, x.loss, 1e-5 * x.loss) << ranks << " ranks, epoch " << e + 1;
      EXPECT_NEAR(y.mean_abs_error_per_m, x.mean_abs_error_per_m, 1e-4 * x.mean_abs_error_per_m)
          << ranks << " ranks, epoch " << e + 1;
      EXPECT_NEAR(y.within_one_bin, x.within_one_bin, 1.5 / 95) << ranks << " ranks";
    }
  }
}

}  // namespace
}  // namespace alvinn::nets
