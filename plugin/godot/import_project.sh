#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Imports a Godot 3.2 project's assets (its glTF models) with the editor, which never exits by
# itself: it is stopped once every named asset's import is written (.import/<file>-*.md5).
# usage: import_project.sh <project dir> <asset file name>...
set -euo pipefail
project="$1"
shift
godot="$(command -v godot3-server)" || { echo "godot3-server is not installed" >&2; exit 1; }
imported() {
  local asset
  for asset in "$@"; do compgen -G "$project/.import/$asset-*.md5" >/dev/null || return 1; done
}
imported "$@" && exit 0
"$godot" --path "$project" --editor --quit >"$project/import.log" 2>&1 &
editor=$!
for _ in $(seq 1 180); do
  imported "$@" && break
  sleep 0.5
done
sleep 1 # let it finish the files it is writing
kill "$editor" 2>/dev/null || true
wait "$editor" 2>/dev/null || true
imported "$@" || { echo "the editor did not import $* (see $project/import.log)" >&2; exit 1; }
