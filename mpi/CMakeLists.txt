# tiled_ecm_mpi (build/tiled_ecm_mpi): the build over the ranks of an MPI job.
# Built only where MPI is found (Debian: libopenmpi-dev); tiled_ecm itself
# never links MPI.
add_executable(tiled_ecm_mpi main.cpp mpi_comm.cpp)
target_link_libraries(tiled_ecm_mpi PRIVATE tecm_cli MPI::MPI_CXX)
