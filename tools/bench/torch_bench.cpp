// alvinn vs libtorch 1.13 (Debian libtorch-dev, CPU) side by side: the same two
// architectures ("mlp" 960→5 sigmoid→30 on 1×30×32, "cnn" conv5×5/24/s2 → conv5×5/36/s2
// → conv3×3/48 → fc100 → fc30 with ReLU on 3×30×32), the same batch, the same thread
// count (torch::set_num_threads), the same loss (soft-target softmax cross-entropy) and
// optimiser (Adam). Prints samples/s for both and the ratio. See docs/BENCHMARKS.md.

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "nets/isa.h"
#include "tools/bench/model_bench.h"
#include "tools/bench/ratio_reporter.h"

namespace alvinn::tools::bench {
namespace {

torch::nn::Sequential torch_model(const std::string& name) {
  namespace nn = torch::nn;
  if (name == "mlp") {
    return nn::Sequential(nn::Flatten(), nn::Linear(960, 5), nn::Sigmoid(), nn::Linear(5, 30));
  }
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(3, 24, 5).stride(2)), nn::ReLU(),
                        nn::Conv2d(nn::Conv2dOptions(24, 36, 5).stride(2)), nn::ReLU(),
                        nn::Conv2d(nn::Conv2dOptions(36, 48, 3)), nn::ReLU(), nn::Flatten(),
                        nn::Linear(432, 100), nn::ReLU(), nn::Linear(100, 30));
}

torch::Tensor torch_input(const ModelCase& mc, int batch) {
  std::vector<float> x(static_cast<std::size_t>(batch) * mc.channels * 30 * 32);
  fill_uniform(x.data(), x.size(), 2);
  return torch::from_blob(x.data(), {batch, mc.channels, 30, 32}).clone();
}

void torch_train_step(benchmark::State& state, ModelCase mc, int batch, int threads) {
  torch::set_num_threads(threads);
  torch::manual_seed(1);
  auto net = torch_model(mc.name);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(1e-4));
  const torch::Tensor x = torch_input(mc, batch);
  std::vector<float> t = soft_targets(batch, 30, 3);
  const torch::Tensor targets = torch::from_blob(t.data(), {batch, 30}).clone();
  for (auto _ : state) {
    opt.zero_grad();
    const torch::Tensor z = net->forward(x);
    torch::Tensor loss = -(targets * torch::log_softmax(z, 1)).sum(1).mean();
    loss.backward();
    opt.step();
    benchmark::DoNotOptimize(loss.data_ptr());
  }
  set_samples_counter(state, batch);
}

void torch_infer(benchmark::State& state, ModelCase mc, int batch, int threads) {
  torch::set_num_threads(threads);
  torch::manual_seed(1);
  auto net = torch_model(mc.name);
  net->eval();
  const torch::Tensor x = torch_input(mc, batch);
  torch::InferenceMode guard;
  for (auto _ : state) {
    const torch::Tensor z = net->forward(x);
    benchmark::DoNotOptimize(z.data_ptr());
  }
  set_samples_counter(state, batch);
}

using BenchFn = void (*)(benchmark::State&, ModelCase, int, int);
struct Impl {
  const char* name;
  BenchFn fn;
};

std::vector<std::string> register_all() {
  const Impl trains[] = {{"alvinn", alvinn_train_step}, {"torch", torch_train_step}};
  const Impl infers[] = {{"alvinn", alvinn_infer}, {"torch", torch_infer}};
  std::vector<std::string> keys;
  for (int threads : bench_threads()) {
    const std::string t = "/t" + std::to_string(threads);
    for (const ModelCase& mc : bench_models()) {
      const std::string train = "train_step/" + mc.name + "/b" + std::to_string(kTrainBatch) + t;
      keys.push_back(train);
      for (const auto& [impl, fn] : trains) {
        auto* b = benchmark::RegisterBenchmark((std::string(impl) + "/" + train).c_str(), fn, mc,
                                               kTrainBatch, threads);
        b->Unit(benchmark::kMicrosecond);
        if (threads > 1) b->UseRealTime();
      }
      for (int batch : {1, 64}) {
        const std::string infer = "infer/" + mc.name + "/b" + std::to_string(batch) + t;
        keys.push_back(infer);
        for (const auto& [impl, fn] : infers) {
          auto* b = benchmark::RegisterBenchmark((std::string(impl) + "/" + infer).c_str(), fn, mc,
                                                 batch, threads);
          b->Unit(benchmark::kMicrosecond);
          if (threads > 1) b->UseRealTime();
        }
      }
    }
  }
  return keys;
}

}  // namespace
}  // namespace alvinn::tools::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("alvinn", alvinn::nets::kernels_summary());
  benchmark::AddCustomContext("torch_threads_default", std::to_string(torch::get_num_threads()));
  alvinn::tools::bench::RatioReporter reporter(alvinn::tools::bench::register_all(),
                                               {"alvinn", "torch"}, "samples/s", "samples/s");
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
