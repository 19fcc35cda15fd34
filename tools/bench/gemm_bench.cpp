// GEMM at the im2col / dense shapes of alvinn's models: our core (nets::gemm, on the process's
// kernel backend: ALVINN_ISA chooses, the header prints it) vs OpenBLAS cblas_sgemm vs plain
// Eigen, 1 and 2 threads, GFLOP/s per run and a ratio table at the end. Run OpenBLAS with its own
// kernel choice: `env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE alvinn_gemm_bench` (see
// docs/BENCHMARKS.md).

#include <benchmark/benchmark.h>
#include <cblas.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "nets/gemm.h"
#include "nets/isa.h"
#include "nets/thread_pool.h"
#include "tools/bench/gemm_shapes.h"
#include "tools/bench/ratio_reporter.h"

namespace alvinn::tools::bench {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMajor>;
using Map = Eigen::Map<RowMajor>;

enum class Impl { kAlvinn, kOpenBlas, kEigen };
const char* impl_name(Impl impl) {
  switch (impl) {
    case Impl::kAlvinn:
      return "alvinn";
    case Impl::kOpenBlas:
      return "openblas";
    case Impl::kEigen:
      return "eigen";
  }
  return "?";
}

void eigen_gemm(const GemmShape& s, const float* a, const float* b, float* c) {
  const bool ta = s.ta == nets::Trans::kYes;
  const bool tb = s.tb == nets::Trans::kYes;
  ConstMap am(a, ta ? s.k : s.m, ta ? s.m : s.k);
  ConstMap bm(b, tb ? s.n : s.k, tb ? s.k : s.n);
  Map cm(c, s.m, s.n);
  if (!ta && !tb) cm.noalias() = am * bm;
  if (ta && !tb) cm.noalias() = am.transpose() * bm;
  if (!ta && tb) cm.noalias() = am * bm.transpose();
  if (ta && tb) cm.noalias() = am.transpose() * bm.transpose();
}

void run_gemm(benchmark::State& state, GemmShape s, Impl impl, int threads) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> a(static_cast<std::size_t>(s.m) * s.k), b(static_cast<std::size_t>(s.k) * s.n),
      c(static_cast<std::size_t>(s.m) * s.n);
  for (auto& x : a) x = dist(rng);
  for (auto& x : b) x = dist(rng);
  const bool ta = s.ta == nets::Trans::kYes;
  const bool tb = s.tb == nets::Trans::kYes;
  const int lda = ta ? s.m : s.k;
  const int ldb = tb ? s.k : s.n;
  nets::ThreadPool pool(threads);
  const nets::Compute cx(nets::active_isa(), &pool);
  openblas_set_num_threads(threads);
  Eigen::setNbThreads(threads);
  for (auto _ : state) {
    switch (impl) {
      case Impl::kAlvinn:
        nets::gemm(cx, s.ta, s.tb, s.m, s.n, s.k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f,
                   c.data(), s.n);
        break;
      case Impl::kOpenBlas:
        cblas_sgemm(CblasRowMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans,
                    s.m, s.n, s.k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f, c.data(), s.n);
        break;
      case Impl::kEigen:
        eigen_gemm(s, a.data(), b.data(), c.data());
        break;
    }
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPs"] =
      benchmark::Counter(s.flops() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// Registers every (shape, threads, library) run; returns the table's row keys in order.
std::vector<std::string> register_all() {
  std::vector<std::string> keys;
  for (int batch : {1, 64, 256}) {
    for (const GemmShape& s : model_gemm_shapes(batch)) {
      for (int threads : {1, 2}) {
        for (Impl impl : {Impl::kAlvinn, Impl::kOpenBlas, Impl::kEigen}) {
          const std::string key = s.name + "/t" + std::to_string(threads);
          if (impl == Impl::kAlvinn) keys.push_back(key);
          const std::string name = std::string(impl_name(impl)) + "/" + key;
          auto* b = benchmark::RegisterBenchmark(name.c_str(), run_gemm, s, impl, threads);
          b->MinTime(0.05);
          // One thread: CPU time, robust to other processes on a shared machine. Two
          // threads: wall time, the only honest measure of a parallel run.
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
  benchmark::AddCustomContext("openblas_core", openblas_get_corename());
  benchmark::AddCustomContext("openblas_config", openblas_get_config());
  alvinn::tools::bench::RatioReporter reporter(
      alvinn::tools::bench::register_all(), {"alvinn", "openblas", "eigen"}, "GFLOPs", "GFLOP/s");
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
