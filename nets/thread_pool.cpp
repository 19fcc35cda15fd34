#include "nets/thread_pool.h"

#include "common/error.h"

namespace alvinn::nets {
namespace {

// True once done() holds, watched for up to ThreadPool::kSpin (false if it did not happen).
template <class Done>
bool spin_until(Done done) {
  const auto until = std::chrono::steady_clock::now() + ThreadPool::kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
    }
    if (std::chrono::steady_clock::now() >= until) return false;
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  ALVINN_CHECK(threads >= 1);
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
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
    pending_.store(tasks - 1);
    generation_.fetch_add(1);
  }
  if (tasks > 1) wake_.notify_all();
  fn(ctx, 0);
  if (tasks > 1) {
    const auto finished = [this] { return pending_.load(std::memory_order_acquire) == 0; };
    if (!spin_until(finished)) {
      std::unique_lock lock(mutex_);
      done_.wait(lock, finished);
    }
  }
  return true;
}

void ThreadPool::worker_loop(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    void (*fn)(void*, int) = nullptr;
    void* ctx = nullptr;
    const auto woken = [&] {
      return stop_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    spin_until(woken);
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, woken);
      if (stop_) return;
      seen = generation_.load();
      if (index >= tasks_) continue;
      fn = fn_;
      ctx = ctx_;
    }
    fn(ctx, index);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // Under the mutex, so a caller between its last check and its sleep cannot miss it.
      std::lock_guard lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace alvinn::nets
