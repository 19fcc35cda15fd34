#include "nets/data_parallel.h"

#include <algorithm>

#include "common/error.h"
#include "nets/thread_pool.h"

namespace alvinn::nets {
namespace {

// [first, end) of part t of `total` things cut into `parts` contiguous parts.
std::size_t part_begin(std::size_t total, int parts, int t) {
  return total * static_cast<std::size_t>(t) / static_cast<std::size_t>(parts);
}

}  // namespace

DataParallel::DataParallel(const Network& net, int batch, Isa isa, ThreadPool* pool)
    : outer_(isa, pool), capacity_(batch), params_(net.param_count()) {
  ALVINN_CHECK(batch >= 1);
  const int shards = pool == nullptr ? 1 : pool->size();
  // The kernels of a shard run on its own thread alone: no pool inside.
  const Compute inner(outer_.isa());
  workspaces_.resize(static_cast<std::size_t>(shards));
  for (int s = 0; s < shards; ++s) {
    const Range r = range(batch, s);
    workspaces_[static_cast<std::size_t>(s)].prepare(net, std::max(1, r.count), inner);
  }
  if (shards > 1) summed_.assign(params_, 0.0f);
}

DataParallel::Range DataParallel::range(int n, int s) const {
  ALVINN_CHECK(n >= 0 && n <= capacity_ && s >= 0 && s < shards());
  const auto nn = static_cast<std::size_t>(n);
  const auto first = part_begin(nn, shards(), s);
  return {static_cast<int>(first), static_cast<int>(part_begin(nn, shards(), s + 1) - first)};
}

void DataParallel::step(int n, Optimizer& opt, std::span<float> params, float lr) {
  ALVINN_CHECK(n >= 1 && n <= capacity_ && params.size() == params_);
  if (shards() == 1) {
    opt.step(params, workspaces_[0].param_grads(), lr);
    return;
  }
  struct Job {
    DataParallel* self;
    int n;
    Optimizer* opt;
    std::span<float> params;
    float lr;
  } job{this, n, &opt, params, lr};
  opt.begin_step();
  outer_.run_tasks(
      shards(),
      [](void* ctx, int t) {
        Job& j = *static_cast<Job*>(ctx);
        DataParallel& dp = *j.self;
        const std::size_t first = part_begin(dp.params_, dp.shards(), t);
        const std::size_t end = part_begin(dp.params_, dp.shards(), t + 1);
        float* sum = dp.summed_.data();
        // Shards in order, the first with samples copied, the others added: a fixed order.
        bool started = false;
        for (int s = 0; s < dp.shards(); ++s) {
          if (dp.range(j.n, s).count == 0) continue;
          const float* g = dp.workspaces_[static_cast<std::size_t>(s)].param_grads().data();
          if (!started) {
            std::copy(g + first, g + end, sum + first);
            started = true;
          } else {
            for (std::size_t i = first; i < end; ++i) sum[i] += g[i];
          }
        }
        j.opt->update(j.params, dp.summed_, j.lr, first, end - first);
      },
      &job);
}

std::span<const float> DataParallel::summed_grads(int n) {
  ALVINN_CHECK(n >= 0 && n <= capacity_);
  summed_.resize(params_);
  bool started = false;
  for (int s = 0; s < shards(); ++s) {
    if (range(n, s).count == 0) continue;
    const std::span<const float> g = workspaces_[static_cast<std::size_t>(s)].param_grads();
    if (!started) {
      std::copy(g.begin(), g.end(), summed_.begin());
      started = true;
    } else {
      for (std::size_t i = 0; i < params_; ++i) summed_[i] += g[i];
    }
  }
  if (!started) std::fill(summed_.begin(), summed_.end(), 0.0f);
  return summed_;
}

std::span<const float> DataParallel::param_grads() const {
  if (shards() == 1) return workspaces_[0].param_grads();
  return summed_;
}

}  // namespace alvinn::nets
