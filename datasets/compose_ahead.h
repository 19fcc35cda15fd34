#pragma once
// Composes video frames on a second thread while the caller encodes the previous ones:
// a bounded ring of frames (a producer/consumer queue with no allocation after the first
// lap). Composing and encoding then overlap instead of adding up.

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <vector>

#include "datasets/video_export.h"

namespace alvinn::datasets {

// Runs source.compose(i) for i in [source.first(), source.last()) on its own thread, at
// most `slots` frames ahead of the consumer. `source` must outlive this object and must
// not be used by anyone else meanwhile.
class ComposeAhead {
 public:
  // Starts the composing thread.
  explicit ComposeAhead(FrameSource& source, size_t slots = 4);
  // Stops the thread (frames not taken are dropped) and joins it.
  ~ComposeAhead();
  ComposeAhead(const ComposeAhead&) = delete;
  ComposeAhead& operator=(const ComposeAhead&) = delete;

  // Waits for the next frame and returns it, valid until the next call; nullptr after the
  // last one. Rethrows, in the caller's thread, whatever compose() threw (e.g. a saliency
  // model that failed), once the frames composed before it were taken.
  const cv::Mat* next();

 private:
  void run();

  FrameSource& source_;
  std::vector<cv::Mat> ring_;
  // Frames composed, handed out, and whose slot is free again (all but the one the caller
  // holds); the producer stays within ring_.size() slots of released_.
  size_t produced_ = 0, consumed_ = 0, released_ = 0;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::thread thread_;
};

}  // namespace alvinn::datasets
