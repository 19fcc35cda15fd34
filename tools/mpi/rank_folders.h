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

// A shared file system (issue 18): with ALVINN_SHARED_FS=1 given to every rank (mpirun -x
// ALVINN_SHARED_FS=1), the ranks see rank 0's output folder at the same path (NFS, Lustre, or
// one host's disk), so episode files need not cross MPI: the rank that records an episode
// puts it into rank 0's folder, the others check it there (size and checksum from its
// outcome) and copy it to their replicas; --resume's folder copy reads rank 0's folder there
// too. Only outcomes cross MPI. The results are the same bits either way.
//
// The setting in the environment: false when unset or 0, true when 1, else alvinn::Error.
bool shared_filesystem_from_env();
// Collective, once from main after the ranks are installed: every rank's ALVINN_SHARED_FS
// must agree with rank 0's (alvinn::Error on every rank alike otherwise); when set, installs
// the mapping from this rank's replica paths to rank 0's (common/ranks.h: shared_output_path).
void setup_shared_filesystem();

// `text` (an error message) with this rank's replica folder taken out of its paths, so that
// it names rank 0's path, as every rank's message does alike.
std::string without_replica_root(const std::string& text);

// Refuses (alvinn::Error) to run command `name` across ranks unless it knows how to:
// dagger, collect and bench do; the rest run as one process.
void check_command_runs_across_ranks(const std::string& name);

// Rank 0's summary line of what crossed between ranks and each rank's seconds in exchanges
// (all of them / those after episode batches: time a rank waited for the others is idle time)
// ("" without ranks). Collective: every rank calls it once, when its command has succeeded.
std::string rank_traffic_summary();

}  // namespace alvinn::tools
