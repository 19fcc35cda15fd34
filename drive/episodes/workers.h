#pragma once
// Episodes in worker processes: libsumo is one simulation per process and SUMO can abort its
// process, so each episode runs in a forked child that sends its result back over a pipe as
// JSON. The parent notices a dead worker, records why, retries the episode once, goes on.
// A worker dies with its parent (PR_SET_PDEATHSIG: SIGKILL when the parent ends, however).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/config_keys.h"
#include "drive/episodes/stats.h"

namespace alvinn::drive {

// How many worker processes a run may use (every command's --workers, a config's workers).
inline const Range kWorkerRange = Range::integers(1, 64);

// Runs episode `index` with `seed` inside the child; `attempt` is 0, then 1 on the retry.
// Throwing alvinn::Error means bad input: the whole run stops with that error.
using EpisodeFn = std::function<EpisodeResult(int index, std::uint64_t seed, int attempt)>;

// Progress report in the parent after each finished (or failed) episode.
using ProgressFn = std::function<void(const EpisodeOutcome&, int done, int total)>;

// Runs `seeds.size()` episodes with at most `workers` children at a time (fork before any
// libsumo call in this process: call this from a process that has not started SUMO).
// Outcomes come back in index order and do not depend on `workers`. Throws alvinn::Error
// when an episode reports bad input (after stopping the other children).
std::vector<EpisodeOutcome> run_in_workers(const std::vector<std::uint64_t>& seeds, int workers,
                                           const EpisodeFn& fn, const ProgressFn& progress = {});

// A child's exit status as text: "exited with status 3", "killed by signal 9 (Killed)".
std::string describe_exit_status(int wait_status);

}  // namespace alvinn::drive
