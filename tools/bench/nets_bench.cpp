// alvinn's networks on their own: per-layer forward and backward, a full training step
// (samples/s at batch 64) and inference (batch 1 latency, batch 64 throughput) for the
// built-in "mlp" and "cnn" models, on 1 and 2 threads, on the process's kernel backend
// (ALVINN_ISA chooses; printed in the header). See docs/BENCHMARKS.md.

#include <benchmark/benchmark.h>

#include <string>
#include <utility>
#include <vector>

#include "nets/isa.h"
#include "nets/layer.h"
#include "nets/model.h"
#include "nets/tensor.h"
#include "nets/thread_pool.h"
#include "tools/bench/model_bench.h"

namespace alvinn::tools::bench {
namespace {

// One layer of a model alone, on buffers of its own: forward (pass 0) or backward
// (pass 1, including dL/dx unless it is the first layer) of `batch` samples.
void layer_pass(benchmark::State& state, ModelCase mc, std::size_t index, int pass, int batch,
                int threads) {
  nets::ThreadPool pool(threads);
  nets::Model model = make_bench_model(mc);
  nets::Layer& layer = model.net.layer(index);
  nets::SampleShape in_shape = model.net.input_shape();
  for (std::size_t i = 0; i < index; ++i) in_shape = model.net.layer(i).output_shape();
  nets::Tensor x(batch, in_shape), dx(batch, in_shape);
  nets::Tensor y(batch, layer.output_shape()), dy(batch, layer.output_shape());
  fill_uniform(x.data(), x.size(), 4);
  fill_uniform(dy.data(), dy.size(), 5);
  nets::StandaloneLayer run(layer, batch, nets::Compute(nets::active_isa(), &pool));
  run.forward(x, y);
  nets::Tensor* dx_ptr = index == 0 ? nullptr : &dx;
  for (auto _ : state) {
    if (pass == 0) {
      run.forward(x, y);
      benchmark::DoNotOptimize(y.data());
    } else {
      run.backward(x, y, dy, dx_ptr);
      benchmark::DoNotOptimize(dx.data());
    }
    benchmark::ClobberMemory();
  }
  set_samples_counter(state, batch);
}

// A layer's description as one benchmark-name token ("conv 5x5 24 s2" → "conv_5x5_24_s2").
std::string token(std::string text) {
  for (char& ch : text) {
    if (ch == ' ' || ch == '/') ch = '_';
  }
  return text;
}

void register_all() {
  for (int threads : bench_threads()) {
    const std::string t = "/t" + std::to_string(threads);
    for (const ModelCase& mc : bench_models()) {
      auto* train = benchmark::RegisterBenchmark(
          ("train_step/" + mc.name + "/b" + std::to_string(kTrainBatch) + t).c_str(),
          alvinn_train_step, mc, kTrainBatch, threads);
      train->Unit(benchmark::kMicrosecond);
      if (threads > 1) {
        train->UseRealTime();
        // The step as it was before each thread took a shard of the batch.
        auto* kernels = benchmark::RegisterBenchmark(
            ("train_step_kernel_threads/" + mc.name + "/b" + std::to_string(kTrainBatch) + t)
                .c_str(),
            alvinn_train_step_kernel_threads, mc, kTrainBatch, threads);
        kernels->Unit(benchmark::kMicrosecond)->UseRealTime();
      }
      for (int batch : {1, 64}) {
        auto* infer = benchmark::RegisterBenchmark(
            ("infer/" + mc.name + "/b" + std::to_string(batch) + t).c_str(), alvinn_infer, mc,
            batch, threads);
        infer->Unit(benchmark::kMicrosecond);
        if (threads > 1) infer->UseRealTime();
      }
      const nets::Model model = make_bench_model(mc);
      for (std::size_t i = 0; i < model.net.layer_count(); ++i) {
        for (int pass : {0, 1}) {
          const std::string name = "layer/" + mc.name + "/" + std::to_string(i) + ":" +
                                   token(model.net.layer(i).describe()) + (pass ? "/bwd" : "/fwd") +
                                   "/b" + std::to_string(kTrainBatch) + t;
          auto* b = benchmark::RegisterBenchmark(name.c_str(), layer_pass, mc, i, pass, kTrainBatch,
                                                 threads);
          b->Unit(benchmark::kMicrosecond);
          if (threads > 1) b->UseRealTime();
        }
      }
    }
  }
}

}  // namespace
}  // namespace alvinn::tools::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("alvinn", alvinn::nets::kernels_summary());
  alvinn::tools::bench::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
