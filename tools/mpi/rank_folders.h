#pragma once
// The run folders of ranks (issue 18), on top of common/ranks.h (no MPI here). Every rank runs
// the same command; rank 0 writes the real output (the run folder, the dataset, the results
// file); every other rank keeps a replica of it under a private scratch folder on its own host,
// so that no shared file system is needed: drive/episodes/ranked_workers.h copies each
// episode's files to every rank, and sync_folder_from_rank0 copies a folder that exists before
// the run (--resume, appending to a dataset) from rank 0 to the others.

#include <string>

namespace alvinn::tools {

// The path this rank writes for the output `path`: `path` itself on rank 0 (and without
// ranks); on rank R > 0 the same absolute path under this rank's replica folder
// (TMPDIR/alvinn-rankR-PID-XXXXXX, removed when the command ends, however it ends).
std::string rank_local_path(const std::string& path);

// Collective: makes this rank's `local` folder a copy of rank 0's `folder` (regular files,
// recursively; lock files are left out), or leaves it absent when rank 0 has none. Nothing on
// rank 0 changes. Counts the bytes in rank_traffic().sync_bytes. No-op without ranks.
void sync_folder_from_rank0(const std::string& folder, const std::string& local);

// Refuses (alvinn::Error) to run command `name` across ranks unless it knows how to:
// dagger, collect and bench do; the rest run as one process.
void check_command_runs_across_ranks(const std::string& name);

// Rank 0's summary line of what crossed between ranks ("" without ranks).
std::string rank_traffic_summary();

}  // namespace alvinn::tools
