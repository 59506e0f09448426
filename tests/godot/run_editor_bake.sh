#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs the editor bake's headless test: assembles the test project in <work> (the addon the build
# made, with its editor plugin enabled, and CesiumMan), imports the glTF with the editor, checks
# that the editor loaded the plugin without a script error, and runs bake_test.gd, which calls
# the bake entry point the editor's action calls (addons/flinch/bake.gd) on CesiumMan, then runs
# the editor with a test plugin (editor_bake/flinch_test) that presses the action itself.
# With the godot_arena_assets program, the model is CesiumMan with an idle animation of its own
# (Flinch's idle written in), which the bake puts in the character's library.
# usage: run_editor_bake.sh <addon dir> <source dir> <work dir> [<godot_arena_assets program>]
set -euo pipefail
addon="$1" source="$2" work="$3" assets="${4:-}"
godot="$(command -v godot3-server)" || { echo "godot3-server is not installed" >&2; exit 1; }

mkdir -p "$work/addons"
cp "$source/tests/godot/editor_bake/project.godot" "$source/tests/godot/editor_bake/bake_test.gd" \
  "$source/tests/godot/flinch_scene.gd" "$work/"
rm -rf "$work/addons/flinch" "$work/addons/flinch_test" "$work/flinch" "$work/.test"
cp -r "$addon" "$work/addons/flinch"
if [[ -n "$assets" ]]; then
  "$assets" --assets "$source/assets" --model "$source/tests/data/models/CesiumMan.glb" \
    --out "$work/CesiumMan.glb" >/dev/null
else
  cp "$source/tests/data/models/CesiumMan.glb" "$work/"
fi

rm -rf "$work/.import"  # the editor runs, and loads the plugin, every time
"$source/plugin/godot/import_project.sh" "$work" CesiumMan.glb
if grep -e "SCRIPT ERROR" -e "addons/flinch/.*\.gd" "$work/import.log"; then
  echo "FAILED: the editor reported an error in the Flinch editor plugin (see $work/import.log)"
  exit 1
fi

log="$work/bake_test.log"
status=0
timeout 300 "$godot" --path "$work" --fixed-fps 60 -s bake_test.gd \
  --library-sources "$source/assets/library" >"$log" 2>&1 || status=$?
grep -v -e "free_static" -e "At: core/os/memory" "$log" | grep -e "FLINCH" -e "Flinch" \
  -e "SCRIPT ERROR" -e "progress" -e "events" || true
grep -q "FLINCH_GODOT_TEST PASS editor_bake" "$log" ||
  { echo "FAILED: editor_bake (status $status, log $log)"; exit 1; }
grep -q "handle_crash" "$log" && { echo "FAILED: Godot crashed"; exit 1; }

# The action in the editor: a test plugin presses it and writes its result; the editor is stopped
# then (it never exits by itself).
rm -rf "$work/flinch" "$work/.test"
mkdir -p "$work/.test"
cp "$source/tests/godot/editor_bake/project_editor.godot" "$work/project.godot"
rm -rf "$work/addons/flinch_test"
cp -r "$source/tests/godot/editor_bake/flinch_test" "$work/addons/flinch_test"
result="$work/.test/editor_result.txt"
"$godot" --path "$work" --editor >"$work/editor.log" 2>&1 &
editor=$!
for _ in $(seq 1 240); do
  [[ -f "$result" ]] && break
  sleep 0.5
done
kill "$editor" 2>/dev/null || true
wait "$editor" 2>/dev/null || true
grep -e "Flinch" -e "SCRIPT ERROR" "$work/editor.log" | grep -v -e "free_static" || true
grep -q "^PASS" "$result" 2>/dev/null ||
  { echo "FAILED: the bake action in the editor: $(cat "$result" 2>/dev/null || echo 'no result')"          "(log $work/editor.log)"; exit 1; }
echo "passed: editor_bake"
