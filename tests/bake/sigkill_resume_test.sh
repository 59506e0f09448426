#!/bin/sh
# SPDX-License-Identifier: MIT
# usage: sigkill_resume_test.sh <flinch-bake> <library.flib>
# A bake killed with SIGKILL part way and started again with the same arguments resumes from its
# journal and writes the same .fobs and .fcls bytes as a bake that was never interrupted.
set -eu
bake=$1
library=$2
. "$(dirname "$0")/reference_bake.sh"
reference_bake "$bake" "$library" '{"seed": 11, "count": 24}' > /dev/null

"$bake" --config "$dir/bake.json" --library "$library" -o "$dir/killed.fobs" \
  --classifier "$dir/killed.fcls" --threads 2 > /dev/null &
pid=$!
# Kill it once the journal holds a few observations (each record is about a kilobyte).
journal="$dir/killed.fobs.journal"
while kill -0 "$pid" 2>/dev/null && [ "$(stat -c %s "$journal" 2>/dev/null || echo 0)" -lt 3000 ]; do
  sleep 0.02
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$dir/killed.fobs" ]; then
  echo "the bake finished before it could be killed: make the test bake bigger" >&2
  exit 1
fi

out=$("$bake" --config "$dir/bake.json" --library "$library" -o "$dir/killed.fobs" \
  --classifier "$dir/killed.fcls" --threads 2)
echo "$out" | head -1
resumed=$(echo "$out" | sed -n 's/.*(\([0-9]*\) resumed from the journal).*/\1/p')
if [ -z "$resumed" ] || [ "$resumed" -eq 0 ]; then
  echo "the restarted bake resumed nothing from the journal" >&2
  exit 1
fi
cmp "$dir/straight.fobs" "$dir/killed.fobs"
cmp "$dir/straight.fcls" "$dir/killed.fcls"
[ ! -f "$journal" ] || { echo "the journal was left behind" >&2; exit 1; }
echo "killed with SIGKILL, resumed $resumed observations: identical .fobs and .fcls"
