#pragma once
// Turns the steps of a running episode into a datasets::Episode: every visited frame with
// the expert's label (whoever drove), the driver's choice, pose and flags; optionally the
// recovery views at every n-th step, rendered with the episode's camera.

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/episode.h"
#include "drive/episodes/episode_runner.h"
#include "drive/drivers/expert.h"
#include "nets/bins.h"

namespace alvinn::drive {

// What to record besides the steps.
struct RecorderOptions {
  nets::BinLayout bins;           // layout of the expert_bin labels
  FrameSource* camera = nullptr;  // renders recovery views (null: none)
  std::vector<double> shift_m;    // [m] one per view, positive = left
  std::vector<double> yaw_rad;    // [rad] one per view, counter-clockwise
  int every_steps = 4;            // views at steps 0, n, 2n, ...
  ExpertParams expert;            // the expert that labels the views
  // What a video of the episode needs besides the steps (all off for training data):
  bool keep_map = false;            // the road network (lane centre lines, widths)
  bool keep_traffic = false;        // the other vehicles' boxes at every step
  bool keep_driver_output = false;  // the driver's bins.count output units per step (zeros
                                    // at steps whose driver had none, e.g. the expert)
};

// Collects one episode; observer() is the EpisodeOptions::observer to install. Owns the
// episode being built; the recovery-view frame buffer is reused between views.
class EpisodeRecorder {
 public:
  explicit EpisodeRecorder(RecorderOptions options);
  // A StepObserver that appends each step (and its recovery views) to episode().
  StepObserver observer();
  // The episode recorded so far; fill in the attributes (scenario, seed, ...) before writing.
  datasets::Episode& episode() { return episode_; }
  // Steps the learner drove on which its curvature differed from the expert's label by more
  // than one bin (the "new data still differs" measure of DAgger's stopping rule).
  std::int64_t disagreements() const { return disagreements_; }
  std::int64_t learner_steps() const { return learner_steps_; }

 private:
  void record(const StepRecord& r);
  void record_map(const World& world);
  void record_traffic(const World& world);

  RecorderOptions opt_;
  datasets::Episode episode_;
  Frame view_;
  std::vector<float> output_;  // this step's driver output (bins.count values)
  bool have_output_ = false;   // some step had a driver output (driver_output recorded)
  PathProjection hint_;        // the car's last projection on the route (recovery-view labels)
  bool have_hint_ = false;
  std::int64_t disagreements_ = 0, learner_steps_ = 0;
};

}  // namespace alvinn::drive
