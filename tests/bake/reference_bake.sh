# SPDX-License-Identifier: MIT
# Sourced by the bake's command-line tests: the bake they compare against.
# reference_bake <flinch-bake> <library.flib> <bake.json text>
#   makes $dir, a temp folder removed on exit, with $dir/bake.json holding the config, and bakes
#   it in one uninterrupted process to $dir/straight.fobs and $dir/straight.fcls.
reference_bake() {
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
  printf '%s\n' "$3" > "$dir/bake.json"
  "$1" --config "$dir/bake.json" --library "$2" -o "$dir/straight.fobs" \
    --classifier "$dir/straight.fcls"
}
