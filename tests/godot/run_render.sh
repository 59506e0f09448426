#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The rendered arena test: samples/godot_arena/render.sh records two throws at 320x180 in Godot
# (GLES3 under Xvfb), then render_check.gd compares the frames of each anticipation with the
# idle frame.
# The model is the arena's: CesiumMan with Flinch's idle as its own animation, which
# godot_arena_assets writes.
# usage: run_render.sh <addon dir> <source dir> <work dir> <godot_arena_assets program>
set -euo pipefail
addon="$1" source="$2" work="$3" assets="$4"
mkdir -p "$work"
"$assets" --assets "$source/assets" --model "$source/tests/data/models/CesiumMan.glb" --out "$work/cesium_man_idle.glb" >/dev/null
"$source/samples/godot_arena/render.sh" "$addon" "$source" "$work/project" "$work/frames" 140 \
  320x180 "$work/cesium_man_idle.glb" 2
mkdir -p "$work/check"
cp "$source/tests/godot/render_check.gd" "$work/check/"
printf 'config_version=4\n' >"$work/check/project.godot"
log="$work/check.log"
godot3-server --path "$work/check" -s render_check.gd --record "$work/frames" >"$log" 2>&1 || true
grep -e "sway" -e "^frame" -e "FLINCH_RENDER_CHECK" "$log" || true
grep -q "FLINCH_RENDER_CHECK PASS" "$log" || { echo "FAILED (see $log)"; exit 1; }
