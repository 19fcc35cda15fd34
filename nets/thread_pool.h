#pragma once
// ThreadPool: persistent worker threads that run one job split into a few tasks (one per
// thread), for the nets kernels (the GEMM's column blocks, the direct convolutions' samples).
// A pool belongs to its caller (a trainer, a benchmark, a test) and reaches the kernels
// through nets::Compute (nets/compute.h); nothing in nets keeps a pool of its own, so two
// callers with two pools never share or switch each other's threads.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace alvinn::nets {

// Persistent workers; the calling thread always runs task 0 itself. Not copyable or movable
// (workers hold its address); the destructor stops and joins the workers. A worker that has
// finished a task, and a caller waiting for its workers, first watch for the next event for
// up to kSpin before sleeping on a condition variable: a training step hands the workers a
// job every millisecond or less, and waking a sleeping thread costs tens of microseconds.
class ThreadPool {
 public:
  // Starts threads - 1 workers (threads ≥ 1, checked; 1 means everything runs on the caller).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Number of threads including the caller.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(ctx, t) for t in [0, tasks) (1 ≤ tasks ≤ size()), task 0 on the caller, and
  // returns true when all have finished. One job at a time: if another thread's job is
  // running, returns false at once having run nothing, so the caller can work alone.
  bool try_run(int tasks, void (*fn)(void*, int), void* ctx);

  // How long a waiting thread watches before it sleeps.
  static constexpr std::chrono::microseconds kSpin{50};

 private:
  void worker_loop(int index);

  std::mutex job_mutex_;  // held by the thread whose job is running
  std::mutex mutex_;      // guards the fields below
  std::condition_variable wake_;
  std::condition_variable done_;
  std::atomic<std::uint64_t> generation_{0};  // written under mutex_, watched without it
  int tasks_ = 0;
  std::atomic<int> pending_{0};  // tasks of the current job still running on workers
  std::atomic<bool> stop_{false};
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::vector<std::thread> workers_;
};

}  // namespace alvinn::nets
