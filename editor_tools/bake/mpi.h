// SPDX-License-Identifier: MIT
// flinch-bake's MPI mode (`mpirun -np N flinch-bake --mpi ...`): rank r of N bakes shard r/N
// (with its own journal, so a rank restarted after a crash resumes), and rank 0 gathers every
// rank's observations, merges them and writes the result: the same bytes as a bake on one
// machine. Built when CMake finds OpenMPI; otherwise --mpi is refused with a message.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace flinch::tools {

class MpiSession {
 public:
  /// Whether this build has MPI.
  static bool available();
  /// MPI_Init (only when available()).
  MpiSession(int* argc, char*** argv);
  ~MpiSession();  ///< MPI_Finalize
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Every rank's bytes, in rank order, on rank 0; empty on the others. Collective.
  std::vector<std::vector<std::byte>> gather(std::span<const std::byte> mine) const;
  /// Ends every rank: a rank that failed cannot leave the others waiting in gather().
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace flinch::tools
