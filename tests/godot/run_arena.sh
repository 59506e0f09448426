#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs the Godot plugin's headless test: assembles the test project in <work> from the addon
# the build made, CesiumMan and Flinch's default assets, imports the glTF with the editor (which
# never exits by itself: it is stopped once the import is written), and runs one scenario of
# arena_test.gd in godot3-server, as fast as it goes (--fixed-fps).
# usage: run_arena.sh <addon dir> <source dir> <work dir> <scenario>
#                     [<another library .flib> | - [<godot_arena_assets program>]]
# The other library is bad_input's (a library the classifier does not fit); the program writes
# own_idle's model, CesiumMan with an idle animation of its own.
set -euo pipefail
addon="$1" source="$2" work="$3" scenario="$4" other_library="${5:--}" assets="${6:-}"
godot="$(command -v godot3-server)" || { echo "godot3-server is not installed" >&2; exit 1; }

mkdir -p "$work/addons" "$work/flinch"
cp "$source/tests/godot/arena/project.godot" "$source/tests/godot/arena/arena_test.gd" \
  "$source/tests/godot/flinch_scene.gd" "$work/"
rm -rf "$work/addons/flinch"
cp -r "$addon" "$work/addons/flinch"
cp "$source/tests/data/models/CesiumMan.glb" "$work/"
cp "$source/assets/default.flib" "$source/assets/default.fcls" "$source/assets/reactions.flib" \
  "$work/flinch/"
rm -f "$work/flinch/other.flib"
[[ "$other_library" != - ]] && cp "$other_library" "$work/flinch/other.flib"
models=(CesiumMan.glb)
if [[ -n "$assets" ]]; then
  "$assets" --assets "$source/assets" --model "$source/tests/data/models/CesiumMan.glb" \
    --out "$work/with_idle.glb" >/dev/null
  cmp -s "$work/with_idle.glb" "$work/CesiumManIdle.glb" || cp "$work/with_idle.glb" "$work/CesiumManIdle.glb"
  models+=(CesiumManIdle.glb)
fi

"$source/plugin/godot/import_project.sh" "$work" "${models[@]}"

log="$work/$scenario.log"
status=0
timeout 300 "$godot" --path "$work" --fixed-fps 60 -s arena_test.gd --scenario "$scenario" \
  >"$log" 2>&1 || status=$?
grep -v -e "free_static" -e "At: core/os/memory" "$log" | grep -e "FLINCH" -e "Flinch" -e "events" \
  -e "bones" -e "SCRIPT ERROR" -e "crash" || true
grep -q "FLINCH_GODOT_TEST PASS $scenario" "$log" || { echo "FAILED: $scenario (status $status, log $log)"; exit 1; }
if [[ "$scenario" == bad_input ]]; then
  # Each bad input is named in a Godot error.
  messages=("cannot read the clip library 'res://flinch/missing.flib'"
            "cannot read the hit reactions 'res://flinch/missing_reactions.flib'"
            "res://flinch/default.fcls failed"
            "creating the character from the Skeleton failed" "lacks")
  [[ "$other_library" != - ]] && messages+=("the classifier against the library failed")
  for message in "${messages[@]}"; do
    grep -q "$message" "$log" || { echo "FAILED: no Godot error says: $message"; exit 1; }
  done
fi
grep -q "handle_crash" "$log" && { echo "FAILED: Godot crashed"; exit 1; }
echo "passed: $scenario"
