#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Assembles the Godot arena project (this folder, the Flinch addon the build made, the character
# model and Flinch's default assets), imports its model with the editor, and plays it in Godot
# under a virtual X display (Xvfb; Mesa's llvmpipe draws GLES3 without a GPU), recording its
# frames, events and contact sheet into <record dir> (recorder.gd). Rendering runs at 30 frames
# a second of game time, the physics at 60.
# usage: render.sh <addon dir> <source dir> <project dir> <record dir> <frames> <width>x<height>
#                  [<model .glb> [<launcher throws>]]
set -euo pipefail
# Godot runs in the project's folder: every path is made absolute first.
addon="$(realpath -m "$1")" source="$(realpath -m "$2")" project="$(realpath -m "$3")"
record="$(realpath -m "$4")" frames="$5" size="$6"
model="$(realpath -m "${7:-$source/tests/data/models/CesiumMan.glb}")"
throws="${8:-}"
for tool in godot3 xvfb-run; do
  command -v "$tool" >/dev/null || { echo "$tool is not installed (./flinch.sh setup)" >&2; exit 1; }
done

mkdir -p "$project/flinch" "$project/addons"
cp "$source"/samples/godot_arena/{project.godot,arena.tscn,arena.gd,launcher.gd,recorder.gd} "$project/"
rm -rf "$project/addons/flinch"
cp -r "$addon" "$project/addons/flinch"
cmp -s "$model" "$project/CesiumMan.glb" || cp "$model" "$project/CesiumMan.glb"
cp "$source/assets/default.flib" "$source/assets/default.fcls" "$source/assets/reactions.flib" \
  "$project/flinch/"
"$source/plugin/godot/import_project.sh" "$project" CesiumMan.glb

rm -rf "$record"
mkdir -p "$record"
extra=()
[[ -n "$throws" ]] && extra+=(--throws "$throws")
status=0
timeout 900 xvfb-run -a -s "-screen 0 ${size}x24" \
  godot3 --path "$project" --video-driver GLES3 --resolution "$size" --fixed-fps 30 \
  --record "$record" --frames "$frames" "${extra[@]}" >"$record/godot.log" 2>&1 || status=$?
if [[ ! -f "$record/record.json" ]]; then
  echo "the arena did not finish recording (status $status; see $record/godot.log)" >&2
  exit 1
fi
grep -q "handle_crash" "$record/godot.log" && { echo "Godot crashed (see $record/godot.log)" >&2; exit 1; }
echo "recorded $frames frames of the arena into $record"
