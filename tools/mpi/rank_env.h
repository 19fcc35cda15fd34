#pragma once
// How many ranks the launcher (mpirun, srun) started, read from its environment, with or
// without MPI in this build.

#include <cstdlib>

namespace alvinn::tools {

// OMPI_COMM_WORLD_SIZE (Open MPI), else PMI_SIZE / PMIX_SIZE (Slurm, MPICH); 1 when absent.
inline int launched_rank_count() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(name); v != nullptr && std::atoi(v) > 0) return std::atoi(v);
  }
  return 1;
}

}  // namespace alvinn::tools
