# SPDX-License-Identifier: MIT
# The bake's command line end to end (the doctest suite covers the library):
#   bake_mpi_two_ranks  mpirun -np 2 flinch-bake --mpi gives the same .fobs and .fcls bytes as a
#                       bake on one process. Registered when the tools are built with OpenMPI.
#                       Not under the sanitizers: OpenMPI's own start-up allocations are never
#                       freed, which LeakSanitizer reports as leaks of ours.
if(NOT TARGET flinch-bake OR FLINCH_SANITIZE)
  return()
endif()
find_package(MPI COMPONENTS C QUIET)
if(NOT MPI_C_FOUND OR NOT MPIEXEC_EXECUTABLE)
  return()
endif()
add_test(NAME bake_mpi_two_ranks
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/mpi_bake_test.sh $<TARGET_FILE:flinch-bake>
          ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/assets/default.flib)
