// Distributing a sweep over MPI ranks. A process started by an MPI launcher (mpirun, srun:
// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment) joins MPI_COMM_WORLD; any other
// process is one rank of one and never touches MPI. Built without MPI (MMCA_WITH_MPI=OFF or no
// MPI found), every process is rank 0 of 1.
#pragma once

#include <nlohmann/json.hpp>

namespace mmca::simulation::mpi {

struct World {
  int rank = 0;
  int size = 1;
  bool active = false;  // MPI was initialised
};

/// Initialises MPI on first use when launched by mpirun/srun (finalised at exit).
World world();

/// True when this build has MPI.
bool available();

/// Gathers every rank's run records (arrays of objects with "index") on rank 0, in index
/// order; the other ranks get an empty array. Without MPI: `mine` itself.
nlohmann::json gather_runs(const World& world, nlohmann::json mine);

}  // namespace mmca::simulation::mpi
