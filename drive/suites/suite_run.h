#pragma once
// Running a benchmark suite: builds every condition's network once (in the parent, before
// any worker forks), then runs the suite's episodes in worker processes (episode_factory.h)
// with the driver, the condition's traffic, length and appearance.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drive/episodes/episode_factory.h"
#include "drive/world/scenario.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "drive/episodes/workers.h"

namespace alvinn::drive {

// How to run a suite.
struct SuiteRunOptions {
  DriverChoice driver;  // the expert or a model file (beta 0: the network drives alone)
  int workers = 1;      // worker processes
  ProgressFn progress;  // optional, called in the parent after each episode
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
