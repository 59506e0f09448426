// SPDX-License-Identifier: MIT
#include "editor_tools/bake/mpi.h"

#include <cstdlib>

#if FLINCH_HAVE_MPI
// OpenMPI's handle macros (MPI_COMM_WORLD, MPI_BYTE, ...) expand to C casts.
#pragma GCC diagnostic ignored "-Wold-style-cast"
// The C API only: OpenMPI's deprecated C++ bindings need a library we do not link.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace flinch::tools {

#if FLINCH_HAVE_MPI

bool MpiSession::available() { return true; }

MpiSession::MpiSession(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::vector<std::vector<std::byte>> MpiSession::gather(std::span<const std::byte> mine) const {
  // Sizes first, then the bytes. An observation set of a shard is far below MPI's 2 GiB count.
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<size_t>(size_));
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(static_cast<size_t>(size_), 0);
  int total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    offsets[r] = total;
    total += counts[r];
  }
  std::vector<std::byte> all(rank_ == 0 ? static_cast<size_t>(total) : 0);
  MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, 0,
              MPI_COMM_WORLD);
  std::vector<std::vector<std::byte>> out;
  if (rank_ != 0) return out;
  for (size_t r = 0; r < counts.size(); ++r) {
    const auto begin = all.begin() + offsets[r];
    out.emplace_back(begin, begin + counts[r]);
  }
  return out;
}

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else

bool MpiSession::available() { return false; }
MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() = default;
std::vector<std::vector<std::byte>> MpiSession::gather(std::span<const std::byte> mine) const {
  return {std::vector<std::byte>(mine.begin(), mine.end())};
}
void MpiSession::abort(int code) const { std::exit(code); }

#endif

}  // namespace flinch::tools
