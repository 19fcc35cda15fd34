#include "nets/compute.h"

#include "nets/backend.h"
#include "nets/thread_pool.h"

namespace alvinn::nets {

Compute::Compute() : Compute(active_isa()) {}

Compute::Compute(Isa isa, ThreadPool* pool) : isa_(isa), backend_(nullptr), pool_(pool) {
  // choose_isa throws the user-facing message when this CPU cannot run isa.
  isa_ = choose_isa(isa_name(isa), cpu_levels());
  backend_ = &detail::backend_for(isa_);
}

Isa Compute::isa() const { return isa_; }

int Compute::threads() const { return pool_ == nullptr ? 1 : pool_->size(); }

ThreadPool* Compute::pool() const { return pool_; }

const detail::Backend& Compute::backend() const { return *backend_; }

void Compute::run_tasks(int tasks, void (*fn)(void*, int), void* ctx) const {
  if (tasks > 1 && pool_ != nullptr && tasks <= pool_->size() && pool_->try_run(tasks, fn, ctx)) {
    return;
  }
  for (int t = 0; t < tasks; ++t) fn(ctx, t);
}

}  // namespace alvinn::nets
