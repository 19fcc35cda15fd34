#pragma once
// Benchmarks of alvinn's own two models (nets/ built-ins "mlp" on 1×30×32 and "cnn" on
// 3×30×32) shared by nets_bench and torch_bench: one training step (forward, softmax
// cross-entropy on soft targets, backward, Adam) and inference, per batch and thread
// count. Each reports the counter "samples/s".

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "nets/compute.h"
#include "nets/data_parallel.h"
#include "nets/losses.h"
#include "nets/model.h"
#include "nets/optimizer.h"
#include "nets/thread_pool.h"

namespace alvinn::tools::bench {

// One benchmarked architecture: our built-in name and its input channels.
struct ModelCase {
  std::string name;          // "mlp" or "cnn" (row label)
  std::string architecture;  // as given to nets::make_model
  int channels;              // input channels of the 30×32 frames
};

inline std::vector<ModelCase> bench_models() { return {{"mlp", "mlp", 1}, {"cnn", "cnn:C=3", 3}}; }

// The model with seeded weights.
inline nets::Model make_bench_model(const ModelCase& mc) {
  nets::InputSpec input;
  input.channels = mc.channels;
  return nets::make_model(mc.architecture, nets::HeadKind::kBins, nets::BinLayout{}, input, 1,
                          "bench:" + mc.name);
}

// Fills n samples of `per` floats uniformly in [-1, 1] (inputs) from a fixed seed.
inline void fill_uniform(float* x, std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  for (std::size_t i = 0; i < count; ++i) x[i] = dist(rng);
}

// Soft targets: per sample a normalised Gaussian hump (σ = 2 bins) at a random bin.
inline std::vector<float> soft_targets(int batch, int bins, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> centre(0.0f, static_cast<float>(bins - 1));
  std::vector<float> t(static_cast<std::size_t>(batch) * bins);
  for (int s = 0; s < batch; ++s) {
    const float c = centre(rng);
    float sum = 0;
    for (int i = 0; i < bins; ++i) sum += t[s * bins + i] = std::exp(-(i - c) * (i - c) / 8.0f);
    for (int i = 0; i < bins; ++i) t[s * bins + i] /= sum;
  }
  return t;
}

inline void set_samples_counter(benchmark::State& state, int batch) {
  state.counters["samples/s"] =
      benchmark::Counter(batch, benchmark::Counter::kIsIterationInvariantRate);
}

// One full training step per iteration at `batch`, on `threads` threads (a pool of its own)
// and the process's kernel backend (ALVINN_ISA chooses), as nets::train runs it: each thread
// a fixed shard of the batch (nets/data_parallel.h), the gradients summed and the Adam step
// taken by parameter slices.
inline void alvinn_train_step(benchmark::State& state, ModelCase mc, int batch, int threads) {
  nets::ThreadPool pool(threads);
  nets::Model model = make_bench_model(mc);
  nets::DataParallel dp(model.net, batch, nets::active_isa(), &pool);
  std::vector<float> x(static_cast<std::size_t>(batch) * model.net.input_shape().size());
  fill_uniform(x.data(), x.size(), 2);
  const std::vector<float> targets = soft_targets(batch, model.bins.count, 3);
  const int per = model.net.input_shape().size();
  for (int s = 0; s < dp.shards(); ++s) {
    const nets::DataParallel::Range r = dp.range(batch, s);
    nets::Tensor& in = dp.workspace(s).input();
    in.set_batch(r.count);
    std::copy(x.begin() + static_cast<std::ptrdiff_t>(r.first) * per,
              x.begin() + static_cast<std::ptrdiff_t>(r.first + r.count) * per, in.data());
  }
  std::vector<double> losses(static_cast<std::size_t>(dp.shards()));
  auto pass = [&](int s) {
    const nets::DataParallel::Range r = dp.range(batch, s);
    nets::Workspace& ws = dp.workspace(s);
    model.net.forward(ws);
    losses[static_cast<std::size_t>(s)] = nets::softmax_cross_entropy(
        ws.output(), targets.data() + static_cast<std::size_t>(r.first) * model.bins.count,
        &ws.output_grad(), nullptr, batch);
    model.net.backward(ws);
  };
  nets::Optimizer opt(nets::OptimizerConfig{}, model.net.param_count());
  for (auto _ : state) {
    dp.for_each_shard(pass);
    dp.step(batch, opt, model.net.params(), 1e-4f);
    benchmark::DoNotOptimize(losses.data());
  }
  set_samples_counter(state, batch);
}

// The training step as it ran before data parallelism: the whole batch in one workspace,
// threads only inside the large kernels (the GEMMs' column blocks, the direct convolutions'
// samples), the Adam step on the caller. For comparison.
inline void alvinn_train_step_kernel_threads(benchmark::State& state, ModelCase mc, int batch,
                                             int threads) {
  nets::ThreadPool pool(threads);
  nets::Model model = make_bench_model(mc);
  nets::Workspace ws;
  ws.prepare(model.net, batch, nets::Compute(nets::active_isa(), &pool));
  ws.input().set_batch(batch);
  fill_uniform(ws.input().data(), ws.input().size(), 2);
  const std::vector<float> targets = soft_targets(batch, model.bins.count, 3);
  nets::Optimizer opt(nets::OptimizerConfig{}, model.net.param_count());
  for (auto _ : state) {
    model.net.forward(ws);
    const double loss = nets::softmax_cross_entropy(ws.output(), targets.data(), &ws.output_grad());
    model.net.backward(ws);
    opt.step(model.net.params(), ws.param_grads(), 1e-4f);
    benchmark::DoNotOptimize(loss);
  }
  set_samples_counter(state, batch);
}

// Forward only (inference) of `batch` samples per iteration.
inline void alvinn_infer(benchmark::State& state, ModelCase mc, int batch, int threads) {
  nets::ThreadPool pool(threads);
  nets::Model model = make_bench_model(mc);
  nets::Workspace ws;
  ws.prepare(model.net, batch, nets::Compute(nets::active_isa(), &pool));
  ws.input().set_batch(batch);
  fill_uniform(ws.input().data(), ws.input().size(), 2);
  for (auto _ : state) {
    model.net.forward(ws);
    benchmark::DoNotOptimize(ws.output().data());
    benchmark::ClobberMemory();
  }
  set_samples_counter(state, batch);
}

// Batch sizes and thread counts every model benchmark runs at.
inline constexpr int kTrainBatch = 64;
inline const std::vector<int>& bench_threads() {
  static const std::vector<int> threads{1, 2};
  return threads;
}

}  // namespace alvinn::tools::bench
