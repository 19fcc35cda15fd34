// What two cores of this machine give for two kinds of plain work, as the reference for the
// two-thread and two-worker targets of the render and drive benchmarks: a compute-bound loop
// (independent multiply-adds in registers, saturating the FMA pipes) and a cache-bound loop
// (read-modify-write sweeps over a private buffer), each on 1 thread, then on 2 threads at once.
// Best of interleaved repetitions, since other load only ever slows a run down. Usage:
// alvinn_scaling_probe [buffer_kib=4096] [repetitions=5]

#include <algorithm>
#include <barrier>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// ~0.5 s of multiply-adds on 12 independent 8-wide accumulators held in registers, enough to
// keep both FMA pipes of a core busy: two threads on SMT siblings of one core get ~1x
// together, two real cores 2x. Returns a value the optimiser must keep.
double compute_work() {
  using V = double __attribute__((vector_size(64)));
  constexpr int kChains = 12;
  V acc[kChains];
  const V mul = V{} + 1.0000001, add = V{} + 1e-9;
  for (int c = 0; c < kChains; ++c) acc[c] = V{} + (1.0 + c * 1e-9);
  for (int k = 0; k < 60'000'000; ++k) {
#pragma GCC unroll 12
    for (int c = 0; c < kChains; ++c) acc[c] = acc[c] * mul + add;
  }
  double s = 0;
  for (int c = 0; c < kChains; ++c)
    for (int l = 0; l < 8; ++l) s += acc[c][l];
  return s;
}

// Sweeps a private buffer of `bytes` read-modify-write, about 2 GB of traffic in all.
double cache_work(std::size_t bytes) {
  std::vector<std::uint32_t> v(bytes / sizeof(std::uint32_t), 1);
  const std::size_t sweeps = std::max<std::size_t>(1, (std::size_t{2} << 30) / bytes);
  std::uint64_t s = 0;
  for (std::size_t r = 0; r < sweeps; ++r)
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] += static_cast<std::uint32_t>(i * r);
      s += v[i];
    }
  return static_cast<double>(s);
}

// Seconds for `threads` concurrent copies of `work`, started together; the slowest counts.
template <class F>
double timed(int threads, F work) {
  std::barrier start(threads);
  std::vector<double> seconds(threads);
  std::vector<std::thread> pool;
  volatile double sink = 0;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      start.arrive_and_wait();
      const auto t0 = Clock::now();
      sink = sink + work();
      seconds[t] = std::chrono::duration<double>(Clock::now() - t0).count();
    });
  for (auto& th : pool) th.join();
  return *std::max_element(seconds.begin(), seconds.end());
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t kib = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 4096;
  const int repetitions = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const std::size_t bytes = std::max<std::size_t>(kib, 4) * 1024;
  struct Case {
    const char* name;
    double (*run)(std::size_t);
  };
  const Case cases[] = {
      {"compute-bound (registers)", [](std::size_t) { return compute_work(); }},
      {"cache-bound sweep", [](std::size_t b) { return cache_work(b); }},
  };
  for (const Case& c : cases) {
    double best1 = 1e30, best2 = 1e30;
    for (int r = 0; r < repetitions; ++r) {
      best1 = std::min(best1, timed(1, [&] { return c.run(bytes); }));
      best2 = std::min(best2, timed(2, [&] { return c.run(bytes); }));
    }
    std::printf("%-26s", c.name);
    if (c.run == cases[1].run) std::printf(" (%zu KiB per thread)", kib);
    std::printf(": 1 thread %.3f s, 2 threads %.3f s each -> 2 threads give %.2fx one\n", best1,
                best2, 2.0 * best1 / best2);
  }
  return 0;
}
