#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# flinch.sh: one entry point to set up, build, test and try Flinch on Debian 12.
# Run `./flinch.sh help` for the subcommands. Every step is idempotent: running it twice is cheap.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
# ccache rewrites paths under the root as relative ones, and leaves the build folder out of the
# key of objects with debug information (the sanitizer builds), so a clone in another folder hits
# the same cache.
export CCACHE_BASEDIR="$ROOT"
export CCACHE_NOHASHDIR=true

BUILD_DIR="build"
ASAN_BUILD_DIR="build-asan"
RUNTIME_BUILD_DIR="build-runtime"
FUZZ_BUILD_DIR="build-fuzz"
TSAN_BUILD_DIR="build-tsan"
JOBS="$(nproc)"

# The Debian 12 packages that Flinch needs to build, test and run its tools. This is the only list.
REQUIRED_PACKAGES=(
  build-essential cmake ninja-build pkgconf
  libbullet-dev libsvm-dev libsvm-tools libeigen3-dev libassimp-dev doctest-dev
  liblbfgspp-dev nlohmann-json3-dev libcxxopts-dev libcairo2-dev libbenchmark-dev libtbb-dev
  zlib1g-dev
  libopenmpi-dev openmpi-bin binutils file ccache clang-format clang libtsan2
  mono-mcs mono-runtime
  godot3-server python3
  godot3 xvfb xauth libgl1-mesa-dri ffmpeg
)

# The GDNative headers the Godot plugin builds against are in no Debian binary package: setup
# takes them from Debian's godot3 source package (and generates gdnative_api_struct.gen.h with
# the package's own generator), into this directory, which CMake looks in.
GODOT_DEPS_DIR="build-deps/godot3"
GODOT_SOURCE_PACKAGE="godot3"
GODOT_SOURCE_SUITE="bookworm"

say() { printf 'flinch: %s\n' "$*"; }
die() {
  printf 'flinch: error: %s\n' "$*" >&2
  exit 1
}

usage() {
  cat <<'EOF'
usage: ./flinch.sh <command> [args]

  setup   install the Debian packages Flinch needs (only the missing ones; sudo when not root)
  build   setup, then configure build/ (Ninja, Release) if needed and build it
  test    setup + build, then run every test with ctest (extra args go to ctest)
  demo    setup + build, then run the demo (idle_host into out/demo, walking_host into out/walking)
          and render the Godot arena into out/demo/arena.mp4 and arena_contact_sheet.png
  bench   setup + build, then run the benchmark programs (extra args go to each program)
  runtime-only
          setup, then configure build-runtime/ with the editor tools off and every tools-only
          dependency (nlohmann_json, Assimp, libsvm, Cairo) barred from being found, build the
          runtime, libflinch.so, the tests and the samples (failing if any of them was looked up
          or one of their headers included), and run the tests there
  asan    setup, then build build-asan/ with AddressSanitizer + UBSan and run every test there
  tsan    setup, then build build-tsan/ (runtime, libflinch.so and their tests, no tools) with
          ThreadSanitizer and run the tests that use threads (contexts and worlds on several
          threads, arenas per thread, the synthesis and what-ifs on two threads)
  fuzz [seconds] [target...]
          builds build-fuzz/ with clang, libFuzzer, ASan and UBSan, and fuzzes each target of
          tests/fuzz/ (the .flib/.fcls/.fobs readers, bake configs, role maps, the importer, the
          C ABI's load calls), or only the targets named, for the seconds given (default 60)
          each, seeded from tests/data
  bake-default
          setup + build, then bake assets/default.fcls from assets/default.flib with the committed
          config assets/bake/default.json (the same bytes on every run; about 10 minutes on
          2 cores), bake the held-out sets (one outside the training ranges) and write the
          evaluation, with the noise-floor study (about 10 minutes more), to out/bake/
  bake-rock
          setup + build, then bake assets/rock.fcls (the rock, a second kind of threat) with
          assets/bake/rock.json, its held-out set, and evaluate it beside the ball's classifier on
          the same throws into out/bake/evaluation_rock/ (about 12 minutes on 2 cores)
  format  format every C and C++ file git tracks with .clang-format (Debian 12's clang-format);
          with --check, change nothing and fail, naming the files, if any is not formatted
  clean   remove build/, build-asan/, build-runtime/, build-tsan/ and out/
  help    show this text
EOF
}

# --- setup ------------------------------------------------------------------------------------------

missing_packages() {
  local pkg status
  for pkg in "${REQUIRED_PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${db:Status-Abbrev}' "$pkg" 2>/dev/null || true)"
    if [[ "$status" != ii* ]]; then
      printf '%s\n' "$pkg"
    fi
  done
}

cmd_setup() {
  install_packages
  fetch_godot_headers
}

install_packages() {
  command -v dpkg-query >/dev/null 2>&1 || die "dpkg-query not found: setup supports Debian 12 only"
  local missing=()
  mapfile -t missing < <(missing_packages)
  if ((${#missing[@]} == 0)); then
    say "all ${#REQUIRED_PACKAGES[@]} required packages are installed"
    return 0
  fi
  say "missing packages: ${missing[*]}"

  local as_root=()
  if ((EUID != 0)); then
    command -v sudo >/dev/null 2>&1 ||
      die "not root and sudo is not available; as root run: apt-get install ${missing[*]}"
    as_root=(sudo)
  fi
  say "running apt-get update"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  say "installing ${missing[*]}"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"

  mapfile -t missing < <(missing_packages)
  ((${#missing[@]} == 0)) || die "still missing after apt-get install: ${missing[*]}"
  say "setup done"
}

# The Debian mirror the machine uses (deb.debian.org when none is configured).
debian_mirror() {
  local uri
  uri="$(grep -hoE '^URIs: *http[^ ]*/debian/?$' /etc/apt/sources.list.d/*.sources 2>/dev/null |
    head -n1 | sed -E 's/^URIs: *//')"
  [[ -n "$uri" ]] || uri="$(grep -hoE '^deb +http[^ ]*/debian/? ' /etc/apt/sources.list 2>/dev/null |
    head -n1 | awk '{print $2}')"
  printf '%s\n' "${uri:-http://deb.debian.org/debian}"
}

# Downloads the godot3 source package with apt, through a sources list and state of its own so
# that the machine's apt configuration is left as it was, and keeps its GDNative headers.
fetch_godot_headers() {
  local target="$ROOT/$GODOT_DEPS_DIR/include"
  [[ -f "$target/gdnative_api_struct.gen.h" ]] && return 0
  local work="$ROOT/$GODOT_DEPS_DIR/download"
  rm -rf "$work" "$target"
  mkdir -p "$work/lists/partial" "$work/cache/archives/partial"
  printf 'deb-src %s %s main\n' "$(debian_mirror)" "$GODOT_SOURCE_SUITE" >"$work/sources.list"
  local private=(-o "Dir::Etc::SourceList=$work/sources.list" -o "Dir::Etc::SourceParts=/dev/null"
    -o "Dir::State::Lists=$work/lists" -o "Dir::Cache=$work/cache")
  # As root apt would hand the download to its _apt user, who cannot write into this tree.
  ((EUID != 0)) || private+=(-o "APT::Sandbox::User=root")
  say "fetching Debian's $GODOT_SOURCE_PACKAGE source package for the GDNative headers (about 22 MB)"
  apt-get "${private[@]}" -qq update || die "apt-get update of the deb-src list failed"
  (cd "$work" && apt-get "${private[@]}" -qq source --download-only "$GODOT_SOURCE_PACKAGE") ||
    die "apt-get source --download-only $GODOT_SOURCE_PACKAGE failed"
  local tarball
  tarball="$(compgen -G "$work/*.orig.tar.*" | head -n1)" ||
    die "the $GODOT_SOURCE_PACKAGE source package has no orig tarball in $work"
  local top
  # (tar stops on the closed pipe once head has its line: not a failure.)
  top="$({ tar -tf "$tarball" || true; } | head -n1 | cut -d/ -f1)"
  tar -xf "$tarball" -C "$work" "$top/modules/gdnative/include" \
    "$top/modules/gdnative/gdnative_builders.py" "$top/modules/gdnative/gdnative_api.json" \
    "$top/platform_methods.py"
  mkdir -p "$target"
  cp -r "$work/$top/modules/gdnative/include/." "$target/"
  # The generator the package's SCons build runs, run alone (it needs nothing of SCons).
  python3 - "$work/$top" "$target" <<'PY' || die "generating gdnative_api_struct.gen.h failed"
import sys
root, target = sys.argv[1], sys.argv[2]
sys.path[:0] = [root, root + "/modules/gdnative"]
import gdnative_builders
gdnative_builders.build_gdnative_api_struct(
    [target + "/gdnative_api_struct.gen.h", target + "/gdnative_api_struct.gen.cpp"],
    [root + "/modules/gdnative/gdnative_api.json"], None)
PY
  rm -rf "$work"
  say "GDNative headers in $GODOT_DEPS_DIR/include"
}

# --- build ------------------------------------------------------------------------------------------

# configure_dir DIR [cmake args...]: configures DIR with Ninja unless it is already configured.
# Once configured, the build itself re-runs CMake whenever a CMakeLists.txt changes.
configure_dir() {
  local dir="$1"
  shift
  if [[ -f "$dir/CMakeCache.txt" ]]; then
    if [[ -f "$dir/build.ninja" || -f "$dir/Makefile" ]]; then
      return 0
    fi
    # A cache without a build system: the last configure failed. Try again with the cached
    # generator (naming another one would be refused).
    say "configuring $dir/ again (the last configure did not finish)"
    cmake -S "$ROOT" -B "$dir" "$@"
    return
  fi
  # Every build compiles through ccache (setup installs it): the runtime-only build then reuses
  # what the release build compiled with the same flags.
  local cache=()
  if command -v ccache >/dev/null 2>&1; then
    cache=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  say "configuring $dir/"
  cmake -S "$ROOT" -B "$dir" -G Ninja "${cache[@]}" "$@"
}

build_dir() {
  local dir="$1"
  say "building $dir/ with $JOBS jobs"
  cmake --build "$dir" --parallel "$JOBS"
}

cmd_build() {
  cmd_setup
  configure_dir "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  build_dir "$BUILD_DIR"
}

# --- test -------------------------------------------------------------------------------------------

# run_ctest DIR [ctest args...]: a build with no test registered fails rather than passing silently.
run_ctest() {
  local dir="$1"
  shift
  say "running the tests in $dir/"
  ctest --test-dir "$dir" --output-on-failure --no-tests=error "$@"
}

cmd_test() {
  cmd_build
  run_ctest "$BUILD_DIR" "$@"
}

cmd_asan() {
  cmd_setup
  configure_dir "$ASAN_BUILD_DIR" -DFLINCH_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFLINCH_BUILD_BENCHMARKS=OFF
  build_dir "$ASAN_BUILD_DIR"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" \
    LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    run_ctest "$ASAN_BUILD_DIR" "$@"
}

# --- tsan -------------------------------------------------------------------------------------------

# The test cases that run Flinch on more than one thread; flinch.h's threading contract is what
# they exercise. Built without the editor tools (the threads are the runtime's and the C ABI's).
TSAN_UNIT_CASES='*two threads*,*own arena*,*calling thread*'
TSAN_CAPI_CASES='*several threads*,*different threads*'

cmd_tsan() {
  cmd_setup
  configure_dir "$TSAN_BUILD_DIR" -DFLINCH_TSAN=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFLINCH_BUILD_TOOLS=OFF -DFLINCH_BUILD_SAMPLES=OFF -DFLINCH_BUILD_BENCHMARKS=OFF
  say "building the threaded tests in $TSAN_BUILD_DIR/ with $JOBS jobs"
  cmake --build "$TSAN_BUILD_DIR" --parallel "$JOBS" --target flinch-tests flinch-capi-tests
  local run ran
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
  for run in "flinch-tests:$TSAN_UNIT_CASES" "flinch-capi-tests:$TSAN_CAPI_CASES"; do
    say "ThreadSanitizer: ${run%%:*} -tc='${run#*:}'"
    ran="$("$TSAN_BUILD_DIR/tests/${run%%:*}" --force-colors=0 -tc="${run#*:}" 2>&1)" ||
      die "ThreadSanitizer run of ${run%%:*} failed:"$'\n'"$ran"
    # A filter that matches nothing passes silently: the threaded cases must be there.
    grep -qE 'test cases: +[1-9][0-9]* \| +[1-9][0-9]* passed \| +0 failed' <<<"$ran" ||
      die "ThreadSanitizer run of ${run%%:*} ran no test case or failed one:"$'\n'"$ran"
    grep -E 'test cases:' <<<"$ran" | sed "s/^/  ${run%%:*}: /"
  done
}

# --- runtime-only ---------------------------------------------------------------------------------

# What an engine builds: runtime, plugin, tests and samples, no editor tools. The editor tools'
# dependencies are made unfindable (CMAKE_DISABLE_FIND_PACKAGE_*, and PkgConfig, through which
# Cairo is found), so that a lookup of one of them outside editor_tools/ fails the configure
# (REQUIRED) or shows in the cache, which is checked afterwards: libsvm is found with
# find_path/find_library, which no switch turns off.
TOOLS_ONLY_PACKAGES=(nlohmann_json assimp PkgConfig MPI)
TOOLS_ONLY_HEADERS='/(nlohmann|assimp|cairo|libsvm|openmpi)/'
TOOLS_ONLY_CACHE_ENTRIES='^(nlohmann_json_DIR|assimp_DIR|LIBSVM_[A-Z_]*|CAIRO_[A-Z_]*|PKG_CONFIG_EXECUTABLE|MPI_[A-Z_]*)[:=]'

cmd_runtime_only() {
  cmd_setup
  local guards=() pkg
  for pkg in "${TOOLS_ONLY_PACKAGES[@]}"; do guards+=("-DCMAKE_DISABLE_FIND_PACKAGE_$pkg=ON"); done
  configure_dir "$RUNTIME_BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DFLINCH_BUILD_TOOLS=OFF \
    -DFLINCH_BUILD_TESTS=ON -DFLINCH_BUILD_SAMPLES=ON -DFLINCH_BUILD_BENCHMARKS=OFF "${guards[@]}"
  local looked_up
  looked_up="$(grep -E "$TOOLS_ONLY_CACHE_ENTRIES" "$RUNTIME_BUILD_DIR/CMakeCache.txt" || true)"
  [[ -z "$looked_up" ]] ||
    die "the build without tools looked up editor-tools dependencies:"$'\n'"$looked_up"
  [[ ! -d "$RUNTIME_BUILD_DIR/editor_tools" ]] ||
    die "$RUNTIME_BUILD_DIR/ configured the editor tools although FLINCH_BUILD_TOOLS is OFF"
  build_dir "$RUNTIME_BUILD_DIR"
  # Their headers sit in /usr/include, where a stray #include would compile even with the packages
  # unfindable: the compiler's own record of the headers each object read says whether one did.
  local included
  included="$(ninja -C "$RUNTIME_BUILD_DIR" -t deps | grep -E "$TOOLS_ONLY_HEADERS" | sort -u || true)"
  [[ -z "$included" ]] ||
    die "the build without tools includes editor-tools headers:"$'\n'"$included"
  run_ctest "$RUNTIME_BUILD_DIR" "$@"
}

# --- fuzz -------------------------------------------------------------------------------------------

# libFuzzer targets (tests/fuzz/fuzz.cmake) and the seeds of each: files from tests/data and
# tests/fuzz/seeds. A seed for fuzz_import and fuzz_capi_load starts with the byte that picks the
# format or the call (see their sources).
FUZZ_TARGETS=(fuzz_flib fuzz_fcls fuzz_fobs fuzz_bake_config fuzz_role_map fuzz_import fuzz_capi_load)

# Writes the seeds of target $1 into directory $2.
fuzz_seeds() {
  local target="$1" dir="$2" f
  case "$target" in
    fuzz_flib) cp tests/data/golden/library_v1.flib "$dir/" ;;
    fuzz_fcls) cp tests/fuzz/seeds/tiny_v3.fcls tests/data/golden/classifier_v1.fcls "$dir/" ;;
    fuzz_fobs) cp tests/fuzz/seeds/tiny_v1.fobs "$dir/" ;;
    fuzz_bake_config) cp assets/bake/*.json "$dir/" ;;
    fuzz_role_map) cp tests/fuzz/seeds/role_map.json "$dir/" ;;
    fuzz_import)
      { printf '\x00'; cat tests/data/mocap/cmu_run_excerpt_75f.bvh; } >"$dir/run_excerpt.bvh"
      { printf '\x00'; cat tests/data/mocap/cmu_131_01_stand_blender.bvh; } >"$dir/blender.bvh"
      { printf '\x01'; cat tests/data/mocap/pab_idle_fidget.fbx; } >"$dir/idle_fidget.fbx"
      { printf '\x02'; cat tests/data/models/RobotExpressive.glb; } >"$dir/robot.glb"
      ;;
    fuzz_capi_load)
      { printf '\x00'; cat tests/data/golden/library_v1.flib; } >"$dir/library.flib"
      { printf '\x01'; cat tests/fuzz/seeds/tiny_v3.fcls; } >"$dir/classifier.fcls"
      ;;
  esac
  for f in tests/fuzz/regressions/"$target"/*; do
    [[ -f "$f" ]] && cp "$f" "$dir/"
  done
  return 0
}

# Builds build-fuzz/ (clang, ASan + UBSan + libFuzzer), replays every kept crash input of
# tests/fuzz/regressions/ and fuzzes each target (or those named after $1) for $1 seconds
# (default 60) from its seeds and what earlier runs found (out/fuzz/<target>/corpus). A crash
# stops with the input's path: fix it, then keep the input in tests/fuzz/regressions/<target>/.
cmd_fuzz() {
  local seconds="${1:-60}"
  [[ "$seconds" =~ ^[0-9]+$ ]] || die "fuzz: seconds must be a whole number, not '$seconds'"
  shift || true
  local targets=("${FUZZ_TARGETS[@]}") t
  if (($# > 0)); then
    targets=("$@")
    for t in "${targets[@]}"; do
      [[ " ${FUZZ_TARGETS[*]} " == *" $t "* ]] ||
        die "fuzz: unknown target '$t' (the targets: ${FUZZ_TARGETS[*]})"
    done
  fi
  cmd_setup
  configure_dir "$FUZZ_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DFLINCH_FUZZ=ON -DFLINCH_BUILD_TESTS=OFF \
    -DFLINCH_BUILD_SAMPLES=OFF -DFLINCH_BUILD_BENCHMARKS=OFF
  say "building the fuzz targets in $FUZZ_BUILD_DIR/ with $JOBS jobs"
  cmake --build "$FUZZ_BUILD_DIR" --parallel "$JOBS" --target "${targets[@]}"
  local target out corpus seeds
  for target in "${targets[@]}"; do
    out="out/fuzz/$target"
    corpus="$out/corpus"
    seeds="$out/seeds"
    rm -rf "$seeds"
    mkdir -p "$corpus" "$seeds"
    fuzz_seeds "$target" "$seeds"
    say "fuzzing $target for ${seconds}s (corpus $corpus/, seeds $seeds/)"
    ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1" \
      LSAN_OPTIONS="suppressions=$ROOT/tests/fuzz/lsan.supp" \
      "$FUZZ_BUILD_DIR/tests/fuzz/$target" "$corpus" "$seeds" -max_total_time="$seconds" \
      -artifact_prefix="$out/" -print_final_stats=1 -timeout=30 -rss_limit_mb=4096 \
      >"$out/log.txt" 2>&1 ||
      die "$target failed: see $out/log.txt; the input is $out/crash-* (or leak-*, timeout-*)"
    grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)' "$out/log.txt" |
      sed "s/^/  $target: /" || true
    say "$target: corpus of $(find "$corpus" -type f | wc -l) inputs"
  done
}

# --- demo -------------------------------------------------------------------------------------------

# The demo: the idle-character sample. It throws a seeded sequence of balls at an idle CesiumMan
# through the C ABI and writes out/demo/: demo.gltf (the skinned model), demo_skeleton.gltf,
# demo.bvh, a filmstrip per throw and the summary table (extra arguments go to it, e.g.
# --throws 12 --seed 3).
run_demo() {
  local host="$BUILD_DIR/samples/idle_host"
  [[ -x "$host" ]] || die "$host was not built"
  say "running $host"
  "$host" --headless --out out/demo "$@"
  local walking="$BUILD_DIR/samples/walking_host"
  [[ -x "$walking" ]] || die "$walking was not built"
  say "running $walking"
  "$walking" --headless --out out/walking
  render_godot_arena
}

# The Godot arena (samples/godot_arena) played in Godot under Xvfb, recorded, and encoded.
ARENA_THROWS=6
ARENA_FRAMES=500 # at 30 fps: the six throws, 2.6 s apart from 1 s on, and the last one settling
render_godot_arena() {
  local addon="$BUILD_DIR/godot/addons/flinch" frames="$BUILD_DIR/godot/arena_frames"
  local assets="$BUILD_DIR/samples/godot_arena_assets" model="$BUILD_DIR/godot/cesium_man_idle.glb"
  [[ -d "$addon" ]] || die "$addon was not built (are the GDNative headers in $GODOT_DEPS_DIR?)"
  [[ -x "$assets" ]] || die "$assets was not built"
  # CesiumMan has only a walk: the arena's model carries Flinch's idle as an animation of its own.
  "$assets" --out "$model" >/dev/null || die "$assets could not write $model"
  say "rendering the Godot arena ($ARENA_THROWS throws, $ARENA_FRAMES frames at 640x360; about 2 minutes)"
  samples/godot_arena/render.sh "$addon" "$ROOT" "$BUILD_DIR/godot/arena" "$frames" \
    "$ARENA_FRAMES" 640x360 "$model" "$ARENA_THROWS"
  ffmpeg -loglevel error -y -framerate 30 -i "$frames/frame_%05d.png" -c:v libx264 \
    -pix_fmt yuv420p -crf 22 out/demo/arena.mp4 || die "ffmpeg could not encode out/demo/arena.mp4"
  [[ -f "$frames/contact_sheet.png" ]] || die "the arena recorded no anticipation (see $frames/godot.log)"
  cp "$frames/contact_sheet.png" out/demo/arena_contact_sheet.png
  say "wrote out/demo/arena.mp4 and out/demo/arena_contact_sheet.png"
}

cmd_demo() {
  cmd_build
  run_demo "$@"
}

# --- bench ------------------------------------------------------------------------------------------

cmd_bench() {
  cmd_build
  local benches=()
  mapfile -t benches < <(find "$BUILD_DIR" -type f -name 'flinch-bench*' -perm -u+x | sort)
  ((${#benches[@]} > 0)) ||
    die "no benchmark program in $BUILD_DIR/ (is FLINCH_BUILD_BENCHMARKS on and libbenchmark-dev installed?)"
  local bench
  for bench in "${benches[@]}"; do
    say "running $bench"
    "$bench" "$@"
  done
}

# --- bake-default, bake-rock -----------------------------------------------------------------------

BAKE_OUT="out/bake"

# Bakes a committed classifier and its held-out set from the default library: the training set
# out/bake/<name>.fobs and assets/<classifier>.fcls from assets/bake/<name>.json, and
# out/bake/<heldout>.fobs from assets/bake/<heldout>.json. Resumable: run again after an
# interruption.
bake_classifier_and_heldout() {
  local name="$1" classifier="$2" heldout="$3"
  local bake="$BUILD_DIR/editor_tools/flinch-bake"
  mkdir -p "$BAKE_OUT"
  say "baking $BAKE_OUT/$name.fobs and assets/$classifier.fcls (resumable: run again after an interruption)"
  "$bake" --config "assets/bake/$name.json" --library assets/default.flib \
    -o "$BAKE_OUT/$name.fobs" --classifier "assets/$classifier.fcls" --threads "$JOBS" --progress
  say "baking the held-out set $BAKE_OUT/$heldout.fobs"
  "$bake" --config "assets/bake/$heldout.json" --library assets/default.flib \
    -o "$BAKE_OUT/$heldout.fobs" --threads "$JOBS" --progress
}

# Evaluates assets/<classifier>.fcls on out/bake/<heldout>.fobs (trained on out/bake/<name>.fobs)
# into out/bake/<dir>/; further arguments go to flinch-eval.
evaluate_classifier() {
  local classifier="$1" name="$2" heldout="$3" dir="$4"
  shift 4
  "$BUILD_DIR/editor_tools/flinch-eval" --library assets/default.flib \
    --classifier "assets/$classifier.fcls" --training "$BAKE_OUT/$name.fobs" \
    --heldout "$BAKE_OUT/$heldout.fobs" -o "$BAKE_OUT/$dir" "$@"
}

cmd_bake_default() {
  cmd_build
  bake_classifier_and_heldout default default heldout
  say "baking the held-out throws outside the training ranges $BAKE_OUT/heldout_outside.fobs"
  "$BUILD_DIR/editor_tools/flinch-bake" --config assets/bake/heldout_outside.json \
    --library assets/default.flib -o "$BAKE_OUT/heldout_outside.fobs" --threads "$JOBS" --progress
  say "evaluating into $BAKE_OUT/evaluation/, with the noise floor of 400 held-out throws, the"
  say "verified selector played at six budgets, and the throws outside the training ranges"
  evaluate_classifier default default heldout evaluation \
    --noise-floor assets/bake/heldout.json --noise-scenarios 400 --threads "$JOBS" \
    --verify assets/bake/heldout.json \
    --outside "$BAKE_OUT/heldout_outside.fobs" --outside-config assets/bake/heldout_outside.json
}

# The second kind of threat: assets/rock.fcls from the same library, its held-out set, and its
# evaluation with the ball's classifier scored on the same throws (the choices differ).
cmd_bake_rock() {
  cmd_build
  bake_classifier_and_heldout rock rock heldout_rock
  say "evaluating the rock's classifier, beside the ball's, into $BAKE_OUT/evaluation_rock/"
  evaluate_classifier rock rock heldout_rock evaluation_rock --other-kind assets/default.fcls
}

# --- format -----------------------------------------------------------------------------------------

cmd_format() {
  cmd_setup
  local files=()
  mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
  ((${#files[@]} > 0)) || die "no C or C++ file tracked by git (is this a git checkout?)"
  if [[ "${1:-}" != "--check" ]]; then
    clang-format -i "${files[@]}"
    say "formatted ${#files[@]} files"
    return 0
  fi
  local off
  off="$(clang-format --dry-run "${files[@]}" 2>&1 | grep -oE '^[^:]+:[0-9]+:[0-9]+: (warning|error)' |
    cut -d: -f1 | sort -u || true)"
  [[ -z "$off" ]] || die "not formatted as .clang-format says (./flinch.sh format fixes them):"$'\n'"$off"
  say "all ${#files[@]} C and C++ files follow .clang-format"
}

# --- clean ------------------------------------------------------------------------------------------

cmd_clean() {
  say "removing $BUILD_DIR/ $ASAN_BUILD_DIR/ $RUNTIME_BUILD_DIR/ $TSAN_BUILD_DIR/ out/"
  rm -rf -- "$BUILD_DIR" "$ASAN_BUILD_DIR" "$RUNTIME_BUILD_DIR" "$TSAN_BUILD_DIR" out
}

# --- main -------------------------------------------------------------------------------------------

main() {
  local command="${1:-help}"
  if (($# > 0)); then shift; fi
  case "$command" in
    setup) cmd_setup ;;
    build) cmd_build ;;
    format) cmd_format "$@" ;;
    test) cmd_test "$@" ;;
    demo) cmd_demo "$@" ;;
    bench) cmd_bench "$@" ;;
    runtime-only) cmd_runtime_only "$@" ;;
    asan) cmd_asan "$@" ;;
    tsan) cmd_tsan "$@" ;;
    fuzz) cmd_fuzz "$@" ;;
    bake-default) cmd_bake_default ;;
    bake-rock) cmd_bake_rock ;;
    clean) cmd_clean ;;
    help | -h | --help) usage ;;
    *)
      usage >&2
      die "unknown command: $command"
      ;;
  esac
}

main "$@"
