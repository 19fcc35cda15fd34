#pragma once
// Compute: where the nets kernels run — which backend's kernels (nets/isa.h) and which
// threads (a caller's ThreadPool, or the calling thread alone). Every kernel entry point
// (nets::gemm, im2col, transpose, the direct convolutions) takes one; a Workspace holds the
// one its layers run on. Cheap to copy; borrows the pool. There is no process-wide pool:
// inference runs on one thread unless its caller passes a pool.

#include "nets/isa.h"

namespace alvinn::nets {

class ThreadPool;
namespace detail {
struct Backend;
}

class Compute {
 public:
  // The process's backend (active_isa(); alvinn::Error when ALVINN_ISA is bad) on the calling
  // thread alone.
  Compute();
  // The backend isa on pool's threads (borrowed: it must outlive every use of this Compute;
  // null means the calling thread alone). Throws alvinn::Error if this CPU cannot run isa.
  explicit Compute(Isa isa, ThreadPool* pool = nullptr);

  // The members are out of line on purpose: backend sources, compiled for AVX-512 or AVX2,
  // call them, and must not emit inline copies the linker could hand to generic code.
  Isa isa() const;
  // Threads a job may use: the pool's size, 1 without a pool.
  int threads() const;
  ThreadPool* pool() const;
  // The kernel table (nets/backend.h, internal to nets).
  const detail::Backend& backend() const;

  // Runs fn(ctx, t) for t in [0, tasks), task 0 on the caller, on the pool when there is
  // one, it is free and it has that many threads; otherwise all on the caller in turn. For
  // independent tasks: results must not depend on which thread runs a task.
  void run_tasks(int tasks, void (*fn)(void*, int), void* ctx) const;

 private:
  Isa isa_;
  const detail::Backend* backend_;
  ThreadPool* pool_;
};

}  // namespace alvinn::nets
