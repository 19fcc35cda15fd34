#pragma once
// Episodes spread over MPI ranks (common/ranks.h), each rank running its share in its own
// worker processes (workers.h): ranks × workers processes per run. Every rank runs the same
// program (SPMD), so every rank calls this with the same seeds. Rank 0 keeps the queue: every
// rank starts its first `workers` episodes of the queue's order (the same plan on every rank,
// no message), then each free worker of any rank takes the next one from rank 0 (rank 0 runs
// episodes itself meanwhile), so a rank that got shorter episodes takes more of them and no
// rank waits for another while episodes are left. The order is longest expected first when
// the caller gives `hints`: episodes of one kind take about the same seconds per metre, as
// measured in this process's earlier batches (every rank learns the same from the exchanged
// outcomes); without hints, index order. An episode's seed and content depend on its index
// only, never on the rank that ran it, so the outcomes are those of the single process
// whichever rank ran what. Afterwards every rank holds every outcome and, for episodes that
// write files (`files_of`), a copy of those files at its own path for them: the ranks' folders
// stay replicas of rank 0's, whatever the hosts (no shared file system needed).
// With a shared file system (common/ranks.h: shared_output_path(), set by ALVINN_SHARED_FS=1)
// the files do not cross MPI: the rank that recorded an episode puts its files into rank 0's
// folder itself, only the outcomes and the files' sizes and checksums cross, and every other
// rank checks the files there (a missing or incomplete one stops every rank, naming the rank
// that wrote it and the rank that did not find it) and copies them to its replica.
// Ranks without point-to-point messages (Ranks::has_messages) get the same plan's order
// dealt round-robin, no queue.
//
// Without ranks (one process) this is run_in_workers, bit for bit.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drive/episodes/episode_factory.h"
#include "drive/episodes/workers.h"

namespace alvinn::drive {

// The files episode `index` wrote (on this rank's side), to be copied to every other rank.
using EpisodeFilesFn = std::function<std::vector<std::filesystem::path>(int index)>;

// What a caller knows of an episode's cost before it runs: episodes of one `kind` (a
// scenario's name, say: the same roads and traffic) take about the same seconds per metre of
// `length_m` [m].
struct EpisodeHint {
  std::string kind;
  double length_m = 0;
};

// The hint of an episode spec: its scenario's name and traffic, its length.
EpisodeHint hint_of(const EpisodeSpec& spec);

// Runs the episodes over the ranks × `workers`. `progress` is called on every rank for every
// outcome (first this rank's own as they finish, then the others' in index order, after their
// files are in place). Throws alvinn::Error on every rank alike when an episode on any rank
// reports bad input: "rank R (host H): ..." (rank 0 hands out no more episodes; the episodes
// that did finish, on every rank, are delivered and their files written first, so that
// --resume finds them). `hints` is empty or has one entry per seed.
//
// Test hooks: ALVINN_TEST_FAIL_RANK=R:K gives the episode of index K to rank R (first) and
// makes it fail there with bad input (ALVINN_TEST_FAIL_RANK=0:K works in a single process
// too). ALVINN_TEST_SLOW_EPISODE=K:S makes episode K take S seconds longer, wherever it runs
// (unbalanced episodes, for the queue's tests).
// ALVINN_TEST_SHARED_FS_DROP=R makes rank R leave its files out of rank 0's folder on a shared
// file system (as if it did not share it).
std::vector<EpisodeOutcome> run_across_ranks(const std::vector<std::uint64_t>& seeds, int workers,
                                             const EpisodeFn& fn, const ProgressFn& progress = {},
                                             const EpisodeFilesFn& files_of = {},
                                             const std::vector<EpisodeHint>& hints = {});

}  // namespace alvinn::drive
