#include "nets/trainer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "common/error.h"
#include "nets/synthetic_road.h"

namespace alvinn::nets {
namespace {

// The learning task of the issue: both networks reach ≥ 95% within-±1-bin validation
// accuracy on the synthetic road within a few seconds.
struct LearningCase {
  const char* arch;
  int samples;
  int epochs;
  float lr;
};

Metrics learn(const LearningCase& c, TrainResult* out = nullptr) {
  SyntheticRoadConfig road;
  const auto train_set = make_synthetic_road(road, c.samples, 101);
  const auto val_set = make_synthetic_road(road, 1000, 202);
  Model m = make_model(c.arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "test");
  TrainConfig cfg;
  cfg.epochs = c.epochs;
  cfg.batch = 32;
  cfg.optimizer.learning_rate = c.lr;
  cfg.optimizer.schedule = LrSchedule::kCosine;
  cfg.optimizer.total_epochs = c.epochs;
  const auto t0 = std::chrono::steady_clock::now();
  TrainResult r = train(m, train_set, &val_set, cfg);
  const EpochReport& last = r.epochs.back();
  std::printf("%s: val loss %.4f, within 1 bin %.3f, mean |error| %.5f 1/m, %.0f samples/s\n",
              c.arch, last.validation.loss, last.validation.within_one_bin,
              last.validation.mean_abs_error_per_m, last.samples_per_s);
  std::printf("%s: %.2f s\n", c.arch,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (out != nullptr) *out = r;
  return evaluate(m, val_set);
}

TEST(Trainer, MlpLearnsSyntheticRoad) {
  const Metrics m = learn({"mlp", 4000, 30, 3e-3f});
  EXPECT_GE(m.within_one_bin, 0.95);
}

TEST(Trainer, CnnLearnsSyntheticRoad) {
  const Metrics m = learn({"cnn", 2000, 6, 1e-3f});
  EXPECT_GE(m.within_one_bin, 0.95);
}

}  // namespace
}  // namespace alvinn::nets

namespace alvinn::nets {
namespace {

TEST(Trainer, SameSeedOneThreadGivesIdenticalWeights) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 300, 5);
  auto run = [&](std::uint64_t seed) {
    Model m = make_model("in 1x30x32 | conv 5x5 4 s2 relu | fc 30", HeadKind::kBins, BinLayout{},
                         InputSpec{}, 3, "test");
    TrainConfig cfg;
    cfg.epochs = 2;
    cfg.batch = 16;
    cfg.seed = seed;
    cfg.threads = 1;
    train(m, set, nullptr, cfg);
    return std::vector<float>(m.net.params().begin(), m.net.params().end());
  };
  const auto a = run(11), b = run(11), c = run(12);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
}

// On T threads each thread takes a fixed shard of every batch: two runs with the same seed
// and thread count give the same bits, also when the batch (63) does not divide evenly by
// T and the epoch's last batch (51 samples) is short.
TEST(Trainer, SameSeedAndThreadCountGiveIdenticalWeights) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 300, 5);
  auto run = [&](int threads) {
    Model m = make_model("cnn", HeadKind::kBins, BinLayout{}, InputSpec{}, 3, "test");
    TrainConfig cfg;
    cfg.epochs = 2;
    cfg.batch = 63;
    cfg.seed = 11;
    cfg.threads = threads;
    train(m, set, nullptr, cfg);
    return std::vector<float>(m.net.params().begin(), m.net.params().end());
  };
  for (int threads : {2, 3}) {
    const auto a = run(threads), b = run(threads);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << threads;
  }
}

// Thread counts differ only in the gradients' rounding: one epoch of plain SGD (whose step
// is proportional to the gradient, so a shard's gradient scaled wrongly would show) on 1, 2
// and 3 threads ends at the same weights to float tolerance, with the same loss.
TEST(Trainer, ThreadCountsAgreeToRounding) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 250, 6);
  auto run = [&](int threads, double* loss) {
    Model m = make_model("cnn", HeadKind::kBins, BinLayout{}, InputSpec{}, 4, "test");
    TrainConfig cfg;
    cfg.epochs = 1;
    cfg.batch = 7;
    cfg.seed = 12;
    cfg.threads = threads;
    cfg.optimizer.kind = OptimizerKind::kSgd;
    cfg.optimizer.momentum = 0.0f;
    cfg.optimizer.learning_rate = 0.01f;
    const TrainResult r = train(m, set, nullptr, cfg);
    *loss = r.epochs.back().train_loss;
    return std::vector<float>(m.net.params().begin(), m.net.params().end());
  };
  double loss1 = 0;
  const auto one = run(1, &loss1);
  for (int threads : {2, 3}) {
    double loss = 0;
    const auto many = run(threads, &loss);
    ASSERT_EQ(many.size(), one.size());
    EXPECT_NEAR(loss, loss1, 1e-5 * loss1) << threads;
    double moved = 0;
    for (std::size_t i = 0; i < one.size(); ++i) {
      ASSERT_NEAR(many[i], one[i], 1e-4 + 1e-4 * std::abs(one[i])) << threads << " " << i;
      moved = std::max(moved, static_cast<double>(std::abs(many[i] - one[i])));
    }
    std::printf("%d threads: largest weight difference to 1 thread %.3g\n", threads, moved);
  }
}

TEST(Trainer, EarlyStoppingKeepsTheBestWeights) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 400, 8);
  const auto val = make_synthetic_road(road, 200, 9);
  Model m = make_model("mlp", HeadKind::kBins, BinLayout{}, InputSpec{}, 3, "test");
  TrainConfig cfg;
  cfg.epochs = 200;
  cfg.patience = 2;
  cfg.optimizer.learning_rate = 0.05f;  // too high on purpose: validation loss wobbles
  TrainResult r = train(m, set, &val, cfg);
  EXPECT_TRUE(r.stopped_early);
  EXPECT_LT(r.epochs.size(), 200u);
  EXPECT_EQ(r.epochs.size(), static_cast<std::size_t>(r.best_epoch + cfg.patience));
  EXPECT_GT(r.epochs.back().validation.loss, r.best.loss);
  // The model holds the best epoch's weights, not the last ones.
  EXPECT_NEAR(evaluate(m, val, cfg.batch).loss, r.best.loss, 1e-9);
}

TEST(Trainer, RegressionAndGaussianHeadsLearn) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 3000, 21);
  for (auto [arch, head] : {std::pair{"mlp:H=8,N=1", HeadKind::kRegression},
                            std::pair{"mlp:H=8,N=2", HeadKind::kGaussian}}) {
    Model m = make_model(arch, head, BinLayout{}, InputSpec{}, 3, "test");
    TrainConfig cfg;
    cfg.epochs = 25;
    cfg.batch = 32;
    cfg.optimizer.learning_rate = 3e-3f;
    const TrainResult r = train(m, set, nullptr, cfg);
    EXPECT_GE(r.best.within_one_bin, 0.8) << head_name(head);
  }
}

TEST(Trainer, RejectsBadConfigAndShapes) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 10, 1);
  Model m = make_model("mlp:C=3", HeadKind::kBins, BinLayout{}, InputSpec{3, 30, 32}, 1, "test");
  TrainConfig cfg;
  EXPECT_THROW(train(m, set, nullptr, cfg), Error);
  cfg.epochs = 0;
  cfg.batch = 0;
  try {
    train(m, set, nullptr, cfg);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("epochs must be"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("batch must be"), std::string::npos);
  }
}

}  // namespace
}  // namespace alvinn::nets

namespace alvinn::nets {
namespace {

// Each training run owns its thread pool: two runs on two threads of one process at once,
// each on 2 pool threads, get the bits each gets alone (and the runs differ from each other,
// so a mix-up would show).
TEST(Trainer, TwoConcurrentRunsGetTheirOwnBits) {
  SyntheticRoadConfig road;
  const auto set = make_synthetic_road(road, 400, 5);
  const auto run = [&](std::uint64_t seed) {
    Model m = make_model("cnn", HeadKind::kBins, BinLayout{}, InputSpec{}, seed, "test");
    TrainConfig cfg;
    cfg.epochs = 2;
    cfg.batch = 64;
    cfg.seed = seed;
    cfg.threads = 2;
    train(m, set, nullptr, cfg);
    return std::vector<float>(m.net.params().begin(), m.net.params().end());
  };
  const std::vector<float> alone[2] = {run(21), run(22)};
  std::vector<float> together[2];
  std::thread runs[2];
  for (int i = 0; i < 2; ++i) runs[i] = std::thread([&, i] { together[i] = run(21 + i); });
  for (auto& t : runs) t.join();
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(together[i].size(), alone[i].size());
    EXPECT_EQ(0, std::memcmp(together[i].data(), alone[i].data(), alone[i].size() * sizeof(float)))
        << "run " << i;
  }
  EXPECT_NE(0, std::memcmp(alone[0].data(), alone[1].data(), alone[0].size() * sizeof(float)));
}

}  // namespace
}  // namespace alvinn::nets
