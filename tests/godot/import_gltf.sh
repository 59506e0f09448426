# SPDX-License-Identifier: MIT
# Sourced by the Godot tests' run scripts. import_gltf <project> <model.glb>: imports the model
# with the editor unless its import is there already. The editor never exits by itself (not even
# under --quit): it is stopped once the scene file and its checksum are in .import/. Its output
# is in <project>/import.log.
import_gltf() {
  local work="$1" model="$2" editor
  imported() { compgen -G "$work/.import/$model-*.md5" >/dev/null; }
  if imported; then
    return 0
  fi
  "$godot" --path "$work" --editor --quit >"$work/import.log" 2>&1 &
  editor=$!
  for _ in $(seq 1 180); do
    imported && break
    sleep 0.5
  done
  sleep 1  # let it finish the files it is writing
  kill "$editor" 2>/dev/null || true
  wait "$editor" 2>/dev/null || true
  imported || { echo "the editor did not import $model (see $work/import.log)" >&2; return 1; }
}
