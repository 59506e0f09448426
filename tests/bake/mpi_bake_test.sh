#!/bin/sh
# SPDX-License-Identifier: MIT
# usage: mpi_bake_test.sh <flinch-bake> <mpiexec> <library.flib>
# A 2-rank MPI bake must write the same bytes as a bake in one process.
set -eu
bake=$1
mpiexec=$2
library=$3
. "$(dirname "$0")/reference_bake.sh"
reference_bake "$bake" "$library" '{"seed": 5, "count": 12}'
# Containers and CI runners are often root, which OpenMPI refuses unless told it is deliberate.
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  "$mpiexec" -np 2 --oversubscribe "$bake" --mpi --config "$dir/bake.json" \
  --library "$library" -o "$dir/mpi.fobs" --classifier "$dir/mpi.fcls"
cmp "$dir/straight.fobs" "$dir/mpi.fobs"
cmp "$dir/straight.fcls" "$dir/mpi.fcls"
if ls "$dir"/*.journal >/dev/null 2>&1; then
  echo "a journal was left behind" >&2
  exit 1
fi
echo "2-rank MPI bake: identical .fobs and .fcls"
