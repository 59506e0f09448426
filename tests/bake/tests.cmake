# SPDX-License-Identifier: MIT
# The bake's command line end to end (the doctest suite covers the library, including a resume
# from a torn journal, under the sanitizers too):
#   bake_sigkill_resume  a bake killed with SIGKILL and restarted writes the bytes of one that was
#                        never interrupted.
#   bake_mpi_two_ranks   mpirun -np 2 flinch-bake --mpi gives the same .fobs and .fcls bytes as a
#                        bake on one process. Registered when the tools are built with OpenMPI.
# Neither runs under the sanitizers: the 20x slower bake would make the kill race the end of the
# bake, and OpenMPI's own start-up allocations are never freed, which LeakSanitizer reports.
if(NOT TARGET flinch-bake OR FLINCH_SANITIZE)
  return()
endif()
add_test(NAME bake_sigkill_resume
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/sigkill_resume_test.sh $<TARGET_FILE:flinch-bake>
          ${PROJECT_SOURCE_DIR}/assets/default.flib)

find_package(MPI COMPONENTS C QUIET)
if(NOT MPI_C_FOUND OR NOT MPIEXEC_EXECUTABLE)
  return()
endif()
add_test(NAME bake_mpi_two_ranks
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/mpi_bake_test.sh $<TARGET_FILE:flinch-bake>
          ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/assets/default.flib)
