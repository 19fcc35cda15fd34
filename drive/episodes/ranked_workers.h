#pragma once
// Episodes spread over MPI ranks (common/ranks.h), each rank running its share in its own
// worker processes (workers.h): ranks × workers processes per run. Every rank runs the same
// program (SPMD), so every rank calls this with the same seeds; the assignment is fixed
// (episode i runs on rank i mod N) and an episode's seed and content depend on its index only,
// never on the rank that ran it. Afterwards every rank holds every outcome and, for episodes
// that write files (`files_of`), a copy of those files at its own path for them: the ranks'
// folders stay replicas of rank 0's, whatever the hosts (no shared file system needed).
// With a shared file system (common/ranks.h: shared_output_path(), set by ALVINN_SHARED_FS=1)
// the files do not cross MPI: the rank that recorded an episode puts its files into rank 0's
// folder itself, only the outcomes and the files' sizes and checksums cross, and every other
// rank checks the files there (a missing or incomplete one stops every rank, naming the rank
// that wrote it and the rank that did not find it) and copies them to its replica.
//
// Without ranks (one process) this is run_in_workers, bit for bit.

#include <filesystem>
#include <functional>
#include <vector>

#include "drive/episodes/workers.h"

namespace alvinn::drive {

// The files episode `index` wrote (on this rank's side), to be copied to every other rank.
using EpisodeFilesFn = std::function<std::vector<std::filesystem::path>(int index)>;

// Runs the episodes over the ranks × `workers`. `progress` is called on every rank for every
// outcome (first this rank's own as they finish, then the others' in index order, after their
// files are in place). Throws alvinn::Error on every rank alike when an episode on any rank
// reports bad input: "rank R (host H): ..." (the outcomes of the other ranks are delivered,
// and their files written, first, so that --resume finds them).
//
// Test hook: ALVINN_TEST_FAIL_RANK=R:K makes the episode of index K fail with bad input when
// rank R runs it (ALVINN_TEST_FAIL_RANK=0:K works in a single process too).
// ALVINN_TEST_SHARED_FS_DROP=R makes rank R leave its files out of rank 0's folder on a shared
// file system (as if it did not share it).
std::vector<EpisodeOutcome> run_across_ranks(const std::vector<std::uint64_t>& seeds, int workers,
                                             const EpisodeFn& fn, const ProgressFn& progress = {},
                                             const EpisodeFilesFn& files_of = {});

}  // namespace alvinn::drive
