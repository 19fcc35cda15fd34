#pragma once
// The MPI layer of the command line (issue 18): the one place that includes mpi.h. Under
// `mpirun -np N` (N > 1) it starts MPI and installs the process's ranks (common/ranks.h), over
// which drive/ spreads episodes; without mpirun, or with -np 1, nothing is installed and every
// command runs as the plain single-process one. A build without MPI (ALVINN_MPI=OFF, or no
// libopenmpi-dev) compiles mpi_session_none.cpp instead: it recognises a launch by mpirun and
// says clearly that this build has none.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace alvinn::tools {

// True when the environment says this process is one of several ranks started by mpirun or
// srun (OMPI_COMM_WORLD_SIZE, PMI_SIZE or SLURM_NTASKS-with-PMI above 1).
bool launched_as_ranks();

// Whether this build has MPI (ALVINN_MPI).
bool built_with_mpi();

class MpiSession {
 public:
  // Starts MPI when launched_as_ranks() (and installs the ranks when there are more than one).
  // Throws alvinn::Error when launched as ranks by a build without MPI.
  MpiSession(int* argc, char*** argv);
  // Removes the ranks and ends MPI (MPI_Finalize): the clean end of every rank.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // Ends the whole run now, every rank (MPI_Abort): for an error only this rank knows of.
  [[noreturn]] void abort_all(int code);

  // After an error on this rank: every rank's `mine` (a hash of its error message) in rank
  // order, when every rank reports an error within `timeout_s` seconds (an error that every
  // rank hits alike, such as a bad option, so that it can be said once and every rank can end
  // cleanly); nullopt when some rank does not (it still works: this rank's error is its own)
  // or without ranks. On a communicator of its own, so it never meets the other exchanges.
  std::optional<std::vector<std::uint64_t>> gather_errors(std::uint64_t mine, double timeout_s);

 private:
  bool started_ = false;
  void* error_comm_ = nullptr;  // MPI_Comm of gather_errors (an MPI type kept out of here)
  bool error_pending_ = false;  // a gather_errors timed out
};

}  // namespace alvinn::tools
