#pragma once
// Episodes in worker processes: libsumo is one simulation per process and SUMO can abort its
// process, so each episode runs in a forked child that sends its result back over a pipe as
// JSON. The parent notices a dead worker, records why, retries the episode once, goes on.
// A worker dies with its parent (PR_SET_PDEATHSIG: SIGKILL when the parent ends, however).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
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

// Where run_from_source's episodes come from, one at a time as workers become free: a queue
// that other processes share (drive/episodes/ranked_workers.h: rank 0 hands episodes to
// whichever rank is free).
class EpisodeSource {
 public:
  virtual ~EpisodeSource() = default;
  // The next episode to start here, as (index, seed), or nullopt when there are no more for
  // this process (take is not called again). May wait for another process.
  virtual std::optional<std::pair<int, std::uint64_t>> take() = 0;
  // While episodes run, serve() is called at least every serve_every_ms() [ms] (-1: never),
  // e.g. to answer other processes' requests.
  virtual int serve_every_ms() const { return -1; }
  virtual void serve() {}
};

// Runs the episodes that `source` hands out, at most `workers` at a time, as run_in_workers
// does (each in a forked child, a dead one retried once here, bad input stops them all and
// throws alvinn::Error). `progress` counts this call's episodes of `total`. Returns this
// call's outcomes in the order they finished.
std::vector<EpisodeOutcome> run_from_source(EpisodeSource& source, int workers, const EpisodeFn& fn,
                                            const ProgressFn& progress, int total);

// A child's exit status as text: "exited with status 3", "killed by signal 9 (Killed)".
std::string describe_exit_status(int wait_status);

}  // namespace alvinn::drive
