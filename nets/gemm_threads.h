#pragma once
// Internal to nets' kernels (the GEMM core, the direct convolutions): a pool of persistent
// worker threads that runs one job split into a few tasks (one per thread). Started once by
// nets::set_num_threads, so a call never creates threads.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace alvinn::nets::detail {

// Persistent workers; the calling thread always runs task 0 itself. Not copyable; the
// destructor stops and joins the workers.
class WorkerPool {
 public:
  // Starts threads - 1 workers (threads ≥ 1; 1 means everything runs on the caller).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Number of threads including the caller.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(ctx, t) for t in [0, tasks) (1 ≤ tasks ≤ size()), task 0 on the caller, and
  // returns true when all have finished. One job at a time: if another thread's job is
  // running, returns false at once having run nothing, so the caller can work alone.
  bool try_run(int tasks, void (*fn)(void*, int), void* ctx);

 private:
  void worker_loop(int index);

  std::mutex job_mutex_;  // held by the thread whose job is running
  std::mutex mutex_;      // guards the fields below
  std::condition_variable wake_;
  std::condition_variable done_;
  std::uint64_t generation_ = 0;
  int tasks_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::vector<std::thread> workers_;
};

// Below this many flops a product stays on the calling thread: waking a worker costs a few
// microseconds, which is the whole product at these sizes.
inline constexpr double kParallelFlops = 4.0e6;

// Runs fn(ctx, t) for t in [0, tasks) on the GEMM's pool (nets::set_num_threads), task 0 on
// the caller, and returns when all have finished. If the pool is absent, busy (another
// thread's job) or smaller than tasks, all tasks run on the caller in turn instead. For
// kernels outside the GEMM whose tasks are independent (results must not depend on which
// thread runs a task).
void run_tasks(int tasks, void (*fn)(void*, int), void* ctx);

}  // namespace alvinn::nets::detail
