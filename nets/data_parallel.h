#pragma once
// DataParallel: training passes of one network with a batch cut into fixed shards, one per
// thread of a pool (synchronous data parallelism).
//
// Why shards and not threads inside the kernels: at batch 64 most of a step is small
// products, im2col, bias/ReLU and layout work that cannot be split profitably (FACTS.md:
// "parallelise over the batch"); splitting only the big GEMMs gave 1.25× on two threads.
// Each shard has a Workspace of its own whose kernels run on one thread, so a step costs one
// dispatch to the pool for the passes and one for the update.
//
// Determinism: shard s of a batch of n is always samples [s·n/T, (s+1)·n/T), whichever
// thread runs it; the shards' parameter gradients are summed in shard order (thread t sums
// and updates one fixed slice of the parameters); so the bits depend on the thread count T,
// never on timing. With one thread the pass is a plain Workspace pass and the update a plain
// Optimizer::step (the bits of a single-threaded run).

#include <span>
#include <vector>

#include "nets/compute.h"
#include "nets/network.h"
#include "nets/optimizer.h"

namespace alvinn::nets {

class ThreadPool;

class DataParallel {
 public:
  // Workspaces for batches of up to `batch` samples of net, one shard per thread of pool (one
  // shard when pool is null), kernels of backend isa. Borrows net and pool (they must outlive
  // it). Allocates; throws alvinn::Error when this CPU cannot run isa.
  DataParallel(const Network& net, int batch, Isa isa, ThreadPool* pool);
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int shards() const { return static_cast<int>(workspaces_.size()); }
  int capacity() const { return capacity_; }

  // The samples of a batch of n that shard s takes: [first, first + count); count is 0 for
  // some shards when n < shards().
  struct Range {
    int first = 0;
    int count = 0;
  };
  Range range(int n, int s) const;

  // Shard s's workspace (capacity: the largest shard of a full batch).
  Workspace& workspace(int s) { return workspaces_.at(static_cast<std::size_t>(s)); }

  // Calls fn(s) once for every shard s in [0, shards()), each on its own thread of the pool
  // (shard 0 on the caller), and returns when all are done; in turn on the caller when the
  // pool is busy with another job. fn must not throw; shards must touch disjoint data.
  template <class F>
  void for_each_shard(F& fn) {
    outer_.run_tasks(
        shards(), [](void* ctx, int s) { (*static_cast<F*>(ctx))(s); }, &fn);
  }

  // After every shard with samples in a batch of n ran Network::backward on its workspace:
  // sums their parameter gradients in shard order and takes one step of opt on params (the
  // network's) with learning rate lr, both split over the threads in fixed slices.
  void step(int n, Optimizer& opt, std::span<float> params, float lr);

  // After every shard with samples in a batch of n (0 allowed) ran Network::backward: their
  // parameter gradients summed in shard order (step()'s sum, without the update), on the
  // calling thread; zeros when no shard has samples. For a sum across processes (the trainer's
  // ranks), which then takes the step itself.
  std::span<const float> summed_grads(int n);

  // The batch gradient of the last step (dLoss/dParams, summed over the shards).
  std::span<const float> param_grads() const;

 private:
  Compute outer_;  // the pool, for shards and slices
  int capacity_ = 0;
  std::vector<Workspace> workspaces_;
  std::vector<float> summed_;  // the sum of the shards' gradients (T > 1)
  std::size_t params_ = 0;
};

}  // namespace alvinn::nets
