#include "nets/thread_pool.h"

#include "common/error.h"

namespace alvinn::nets {

ThreadPool::ThreadPool(int threads) {
  ALVINN_CHECK(threads >= 1);
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

bool ThreadPool::try_run(int tasks, void (*fn)(void*, int), void* ctx) {
  ALVINN_CHECK(tasks >= 1 && tasks <= size());
  std::unique_lock job(job_mutex_, std::try_to_lock);
  if (!job.owns_lock()) return false;
  if (tasks > 1) {
    std::lock_guard lock(mutex_);
    fn_ = fn;
    ctx_ = ctx;
    tasks_ = tasks;
    pending_ = tasks - 1;
    ++generation_;
  }
  if (tasks > 1) wake_.notify_all();
  fn(ctx, 0);
  if (tasks > 1) {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }
  return true;
}

void ThreadPool::worker_loop(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    void (*fn)(void*, int) = nullptr;
    void* ctx = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (index >= tasks_) continue;
      fn = fn_;
      ctx = ctx_;
    }
    fn(ctx, index);
    bool last = false;
    {
      std::lock_guard lock(mutex_);
      last = --pending_ == 0;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace alvinn::nets
