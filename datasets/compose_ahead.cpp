#include "datasets/compose_ahead.h"

#include "common/error.h"

namespace alvinn::datasets {

ComposeAhead::ComposeAhead(FrameSource& source, size_t slots)
    : source_(source), ring_(slots), thread_([this] { run(); }) {
  ALVINN_CHECK(slots >= 2);
}

ComposeAhead::~ComposeAhead() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void ComposeAhead::run() {
  try {
    for (size_t i = source_.first(); i < source_.last(); ++i) {
      size_t slot;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || produced_ - released_ < ring_.size(); });
        if (stop_) return;
        slot = produced_ % ring_.size();
      }
      // The slot is ours until produced_ moves past it: compose without the lock.
      source_.compose(i, ring_[slot]);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++produced_;
      }
      changed_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
}

const cv::Mat* ComposeAhead::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  released_ = consumed_;  // the frame handed out last time is free again
  changed_.notify_all();
  changed_.wait(lock, [&] { return produced_ > consumed_ || done_; });
  if (produced_ > consumed_) return &ring_[consumed_++ % ring_.size()];
  if (error_) std::rethrow_exception(error_);
  return nullptr;
}

}  // namespace alvinn::datasets
