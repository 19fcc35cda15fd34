#include "drive/episodes/run_episode.h"

namespace alvinn::drive {

EpisodeResult run_episode(const Scenario& scenario, Policy& policy, const EpisodeOptions& options) {
  EpisodeRunner runner(scenario, options);
  runner.begin();
  policy.reset(options.seed);
  while (!runner.done()) {
    const Sensed& s = runner.sense();
    runner.act(policy.act(s.observation, runner.context()));
    runner.advance();
    runner.judge();
  }
  EpisodeResult result = runner.result();
  result.policy = policy.name();
  return result;
}

}  // namespace alvinn::drive
