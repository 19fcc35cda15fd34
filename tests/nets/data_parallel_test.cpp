#include "nets/data_parallel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <tuple>
#include <vector>

#include "nets/arch.h"
#include "nets/losses.h"
#include "nets/thread_pool.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets {
namespace {

// A batch of inputs in [-1, 1] and soft targets (a normalised hump per sample), seeded.
struct Batch {
  std::vector<float> x, targets, weights;
};

Batch make_batch(const Network& net, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), w(0.5f, 1.5f);
  Batch b;
  b.x.resize(static_cast<std::size_t>(n) * net.input_shape().size());
  for (float& v : b.x) v = u(rng);
  const int k = net.output_shape().size();
  b.targets.assign(static_cast<std::size_t>(n) * k, 0.0f);
  for (int s = 0; s < n; ++s) {
    const float c = (u(rng) + 1.0f) * 0.5f * (k - 1);
    float sum = 0;
    for (int i = 0; i < k; ++i) sum += b.targets[s * k + i] = std::exp(-(i - c) * (i - c) / 8.0f);
    for (int i = 0; i < k; ++i) b.targets[s * k + i] /= sum;
  }
  b.weights.resize(n);
  for (float& v : b.weights) v = w(rng);
  return b;
}

// The single-threaded reference: the whole batch through one workspace.
std::vector<float> reference_grads(const Network& net, const Batch& b, int n, Isa isa) {
  Workspace ws;
  ws.prepare(net, n, Compute(isa));
  ws.input().set_batch(n);
  std::copy(b.x.begin(), b.x.end(), ws.input().data());
  net.forward(ws);
  softmax_cross_entropy(ws.output(), b.targets.data(), &ws.output_grad(), b.weights.data());
  net.backward(ws);
  return {ws.param_grads().begin(), ws.param_grads().end()};
}

// The same batch cut into dp's shards (what nets::train does), then dp.step with plain SGD
// and learning rate 0 (the parameters stay as they were); returns the summed gradient.
std::vector<float> sharded_grads(Network& net, DataParallel& dp, const Batch& b, int n) {
  const int per = net.input_shape().size();
  const int k = net.output_shape().size();
  auto pass = [&](int s) {
    const DataParallel::Range r = dp.range(n, s);
    if (r.count == 0) return;
    Workspace& ws = dp.workspace(s);
    ws.input().set_batch(r.count);
    std::copy(b.x.begin() + static_cast<std::ptrdiff_t>(r.first) * per,
              b.x.begin() + static_cast<std::ptrdiff_t>(r.first + r.count) * per,
              ws.input().data());
    net.forward(ws);
    softmax_cross_entropy(ws.output(), b.targets.data() + static_cast<std::size_t>(r.first) * k,
                          &ws.output_grad(), b.weights.data() + r.first, n);
    net.backward(ws);
  };
  dp.for_each_shard(pass);
  OptimizerConfig sgd;
  sgd.kind = OptimizerKind::kSgd;
  sgd.momentum = 0.0f;
  Optimizer opt(sgd, net.param_count());
  dp.step(n, opt, net.params(), 0.0f);
  return {dp.param_grads().begin(), dp.param_grads().end()};
}

class DataParallelCase : public ::testing::TestWithParam<std::tuple<Isa, int>> {};

// The gradient of a batch cut into T shards equals the single-threaded one to float
// rounding, on every backend, for batches that do not divide evenly (7, 63), one that does
// (64), and one smaller than the thread count (1: some shards empty).
TEST_P(DataParallelCase, ShardedGradientEqualsSingleThreaded) {
  const auto [isa, threads] = GetParam();
  ThreadPool pool(threads);
  for (const char* arch : {"mlp", "cnn:C=3"}) {
    Network net = build_network(arch, "test");
    net.init(3);
    DataParallel dp(net, 64, isa, &pool);
    ASSERT_EQ(dp.shards(), threads);
    for (int n : {7, 63, 64, 1}) {
      const Batch b = make_batch(net, n, 40 + n);
      const std::vector<float> want = reference_grads(net, b, n, isa);
      const std::vector<float> got = sharded_grads(net, dp, b, n);
      ASSERT_EQ(got.size(), want.size());
      double worst = 0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        const double err = std::abs(static_cast<double>(got[i]) - want[i]);
        worst = std::max(worst, err);
        ASSERT_LE(err, testing::kGemmAbsTol + testing::kGemmRelTol * std::abs(want[i]))
            << arch << " batch " << n << " parameter " << i;
      }
      std::printf("%s batch %d on %d threads: largest |difference| %.3g\n", arch, n, threads,
                  worst);
    }
  }
}

// Shard s of a batch is a fixed range: contiguous, in order, covering the batch, sizes
// within one of each other.
TEST_P(DataParallelCase, ShardsCoverTheBatchInOrder) {
  const auto [isa, threads] = GetParam();
  ThreadPool pool(threads);
  Network net = build_network("mlp", "test");
  DataParallel dp(net, 64, isa, &pool);
  for (int n = 1; n <= 64; ++n) {
    int next = 0, smallest = n, largest = 0;
    for (int s = 0; s < dp.shards(); ++s) {
      const DataParallel::Range r = dp.range(n, s);
      EXPECT_EQ(r.first, next) << n << " " << s;
      next += r.count;
      smallest = std::min(smallest, r.count);
      largest = std::max(largest, r.count);
    }
    EXPECT_EQ(next, n);
    EXPECT_LE(largest - smallest, 1);
  }
}

// The same batch twice on T threads gives the same bits (the split does not depend on which
// thread runs a shard or when).
TEST_P(DataParallelCase, RepeatedStepsGiveIdenticalBits) {
  const auto [isa, threads] = GetParam();
  ThreadPool pool(threads);
  Network net = build_network("cnn:C=3", "test");
  net.init(5);
  DataParallel dp(net, 63, isa, &pool);
  const Batch b = make_batch(net, 63, 9);
  const std::vector<float> first = sharded_grads(net, dp, b, 63);
  for (int i = 0; i < 5; ++i) {
    const std::vector<float> again = sharded_grads(net, dp, b, 63);
    ASSERT_EQ(0, std::memcmp(first.data(), again.data(), first.size() * sizeof(float)));
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DataParallelCase,
                         ::testing::Combine(::testing::ValuesIn(testing::test_isas()),
                                            ::testing::Values(2, 3)),
                         testing::isa_threads_param_name);

// One thread is the plain path: the same bits as one workspace and Optimizer::step.
TEST(DataParallel, OneThreadIsThePlainPass) {
  Network net = build_network("cnn:C=3", "test");
  net.init(4);
  const Batch b = make_batch(net, 13, 2);
  const std::vector<float> want = reference_grads(net, b, 13, active_isa());
  ThreadPool pool(1);
  DataParallel dp(net, 13, active_isa(), &pool);
  ASSERT_EQ(dp.shards(), 1);
  const std::vector<float> got = sharded_grads(net, dp, b, 13);
  EXPECT_EQ(0, std::memcmp(got.data(), want.data(), got.size() * sizeof(float)));
}

// Adam in pieces (what the threads' slices do) gives the bits of one whole step.
TEST(DataParallel, OptimizerSlicesGiveTheWholeStepsBits) {
  for (OptimizerKind kind : {OptimizerKind::kAdam, OptimizerKind::kSgd}) {
    OptimizerConfig c;
    c.kind = kind;
    c.weight_decay = 0.01f;
    const std::size_t n = 1001;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> p(n), g(n);
    for (float& v : p) v = u(rng);
    std::vector<float> q = p;
    Optimizer whole(c, n), parts(c, n);
    for (int step = 0; step < 3; ++step) {
      for (float& v : g) v = u(rng);
      whole.step(p, g, 1e-2f);
      parts.begin_step();
      parts.update(q, g, 1e-2f, 700, n - 700);
      parts.update(q, g, 1e-2f, 0, 333);
      parts.update(q, g, 1e-2f, 333, 367);
    }
    EXPECT_EQ(0, std::memcmp(p.data(), q.data(), n * sizeof(float)));
  }
}

}  // namespace
}  // namespace alvinn::nets
