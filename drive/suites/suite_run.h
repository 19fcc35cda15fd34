#pragma once
// Running a benchmark suite: builds every condition's network once (in the parent, before
// any worker forks), then runs the suite's episodes in worker processes with the policy,
// the condition's traffic, length and appearance, and the camera when the policy needs one.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drive/drivers/policy.h"
#include "drive/world/scenario.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "drive/episodes/workers.h"
#include "render/camera.h"

namespace alvinn::drive {

// Makes a fresh policy inside a worker process (called once per episode).
using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

// How to run a suite.
struct SuiteRunOptions {
  PolicyFactory make_policy;    // required
  bool needs_camera = false;    // render frames (network policies); the expert needs none
  render::CameraConfig camera;  // used when needs_camera
  int workers = 1;              // worker processes
  ProgressFn progress;          // optional, called in the parent after each episode
};

// The built scenario of every condition, in the suite's order. Built-ins are written and
// generated networks made (netgenerate) under `work_dir`; throws alvinn::Error when a tool
// refuses (naming the condition).
std::vector<Scenario> prepare_suite(const Suite& suite, const std::string& work_dir);

// Runs every episode of `suite` (see suite_episodes) on the prepared `scenarios` and returns
// the outcomes in episode order; identical for any number of workers. Must be called from a
// process that has not started SUMO. Throws alvinn::Error on bad input from an episode.
std::vector<EpisodeOutcome> run_suite(const Suite& suite, const std::vector<Scenario>& scenarios,
                                      const SuiteRunOptions& options);

}  // namespace alvinn::drive
