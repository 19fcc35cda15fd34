#pragma once
// One episode driven by a Policy: the EpisodeRunner's loop (episode_runner.h) with the
// policy choosing each step's action from the observation.

#include "drive/drivers/policy.h"
#include "drive/episodes/episode_runner.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {

// Runs one episode in this process (it starts and closes a World; no other World may exist)
// with `policy` driving; resets the policy with the episode seed first. The scenario must
// have been through convert_network(). Throws alvinn::Error on bad input (e.g. an ego route
// that is not in the network); failures of the driver are metrics.
EpisodeResult run_episode(const Scenario& scenario, Policy& policy, const EpisodeOptions& options);

}  // namespace alvinn::drive
