// tiled_ecm_mpi: one rank of a build spread over an MPI job (docs/MPI.md).
// The command line is tiled_ecm's build (src/cli/main.cpp); the ranks talk
// through MpiComm.  A separate binary, so that tiled_ecm itself needs no MPI.
#include <mpi.h>

#include <cstdio>

#include "tiled_ecm/mpi/mpi_comm.h"
#include "tiled_ecm/src/cli/commands.h"

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  int code = 0;
  {
    tecm::MpiComm comm(MPI_COMM_WORLD);
    if (provided < MPI_THREAD_SERIALIZED) {
      if (comm.rank() == 0)
        std::fprintf(stderr,
                     "tiled_ecm_mpi: error: this MPI library gives no MPI_THREAD_SERIALIZED (the build's threads "
                     "take turns sending); rebuild it with thread support\n");
      code = 1;
    } else {
      // Help and the summary once: ranks other than 0 print only their own crashes.
      if (comm.rank() != 0 && !std::freopen("/dev/null", "w", stdout)) code = 1;
      if (code == 0) code = tecm::cli::run_main(argc, argv, &comm);
    }
  }
  MPI_Finalize();
  return code;
}
