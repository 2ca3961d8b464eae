#!/usr/bin/env bash
# stoke.sh: set up, build and run stoke on a Debian 12 machine.
#   ./stoke.sh demo    install what is missing, build, simulate and render scenes/campfire.json into out/campfire/
#   ./stoke.sh test    install what is missing, build, run the whole test suite (ctest)
#   ./stoke.sh test --sanitize   the same under AddressSanitizer and UBSan, in build-sanitize/
#   ./stoke.sh build   install what is missing and build only
#   ./stoke.sh fuzz [SECONDS] [TARGET...]   build the fuzz targets with clang's libFuzzer in build-fuzz/
#                      and run each for SECONDS (default 600); tests/fuzz/README.md
set -euo pipefail

cd "$(dirname "$0")"
ROOT=$(pwd)
BUILD_DIR=${STOKE_BUILD_DIR:-$ROOT/build}
JOBS=${STOKE_JOBS:-$(nproc 2>/dev/null || echo 2)}

# The Debian packages the project builds and tests with (docs/toolchain.md lists why each is here).
PACKAGES=(
  build-essential cmake ccache pkg-config
  libtbb-dev libopenvdb-dev libopenvdb-tools libblosc-dev libboost-iostreams-dev
  nlohmann-json3-dev libtinygltf-dev libcli11-dev libgtest-dev libbenchmark-dev libxxhash-dev
  libopenimageio-dev openimageio-tools ffmpeg
  ocl-icd-opencl-dev pocl-opencl-icd opencl-headers opencl-clhpp-headers clinfo
)
# Only `test` needs these: stoke farm's tests start a private one-node Slurm
# (tests/farm/start_slurm.sh, docs/farm.md).
TEST_PACKAGES=(slurm-wlm munge)
# Only `fuzz` needs these: clang and its libFuzzer runtime.
FUZZ_PACKAGES=(clang libfuzzer-14-dev)

usage() {
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
}

missing_packages() {
  local missing=()
  for p in "$@"; do
    # dpkg-query is fast; only packages not fully installed are listed.
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  echo "${missing[@]:-}"
}

# install_packages [EXTRA...]: PACKAGES and EXTRA, whichever are missing.
install_packages() {
  local missing
  missing=$(missing_packages "${PACKAGES[@]}" "$@")
  [ -z "$missing" ] && return 0
  local line="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y $missing"
  if [ "$(id -u)" -ne 0 ]; then
    echo "stoke.sh: these Debian packages are missing: $missing" >&2
    echo "stoke.sh: run this as root, then run ./stoke.sh again:" >&2
    echo "  sudo sh -c '$line'" >&2
    exit 1
  fi
  echo "stoke.sh: installing $missing"
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing
}

# build [CMAKE OPTIONS...]
build() {
  local launcher=()
  if command -v ccache >/dev/null 2>&1; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >/dev/null
  # shellcheck disable=SC2086 # BUILD_TARGETS is a word list
  cmake --build "$BUILD_DIR" -j "$JOBS" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
}

cmd=${1:-}
case "$cmd" in
  demo)
    install_packages
    build
    # The campfire: simulated, then rendered (stoke run).
    "$BUILD_DIR/stoke" run "$ROOT/scenes/campfire.json" --out "$ROOT/out/campfire"
    echo "stoke.sh: the campfire is in $ROOT/out/campfire/:"
    echo "  cache/campfire.0001.vdb ...    OpenVDB caches (density, temperature, vel, fuel, flame, embers, collider);"
    echo "                                 Blender: Add > Volume > Import OpenVDB; Houdini: a File SOP"
    echo "  render/campfire.0001.exr ...   EXR frames (half RGBA, emission, scatter, points, Z)"
    echo "  preview/campfire.0001.png ...  sRGB previews, and preview/campfire.mp4 (the flipbook)"
    ;;
  test)
    install_packages "${TEST_PACKAGES[@]}"
    if [ "${2:-}" = "--sanitize" ]; then
      # Its own folder, so the Release build stays as it is. Leaks in the OpenCL runtime's own
      # allocations (PoCL keeps its device and compiler state until exit) are suppressed by
      # tests/sanitize/lsan.supp; stoke's own are reported.
      BUILD_DIR=${STOKE_SANITIZE_BUILD_DIR:-$ROOT/build-sanitize}
      build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTOKE_SANITIZE=ON
      export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}
      export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$ROOT/tests/sanitize/lsan.supp:print_suppressions=0}
      export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    elif [ -n "${2:-}" ]; then
      echo "stoke.sh: unknown option '$2' for test (expected --sanitize)" >&2
      exit 2
    else
      build
    fi
    export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$BUILD_DIR/pocl-cache}
    mkdir -p "$POCL_CACHE_DIR"
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1800
    ;;
  build)
    install_packages
    build
    ;;
  fuzz)
    install_packages "${FUZZ_PACKAGES[@]}"
    seconds=${2:-600}
    shift $(( $# >= 2 ? 2 : 1 ))
    BUILD_DIR=${STOKE_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}
    BUILD_TARGETS="fuzz_scene fuzz_render_block fuzz_gltf fuzz_obj fuzz_checkpoint fuzz_cache" \
      CXX=clang++ CC=clang build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTOKE_FUZZ=ON
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
    export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$ROOT/tests/fuzz/lsan.supp:print_suppressions=0}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    failed=0
    while read -r target seeds; do
      if [ $# -gt 0 ] && [[ " $* " != *" $target "* && " $* " != *" ${target#fuzz_} "* ]]; then continue; fi
      # New inputs go to build-fuzz/corpus/TARGET (the first folder); crashes to findings/TARGET/.
      mkdir -p "$BUILD_DIR/corpus/$target" "$BUILD_DIR/findings/$target"
      # libFuzzer takes folders: seed files are copied into the working corpus.
      dirs=()
      for seed in $seeds; do
        if [ -d "$seed" ]; then dirs+=("$seed"); else cp "$seed" "$BUILD_DIR/corpus/$target/"; fi
      done
      echo "stoke.sh: fuzzing $target for $seconds s"
      if ! "$BUILD_DIR/tests/fuzz/$target" "$BUILD_DIR/corpus/$target" "${dirs[@]}" -max_total_time="$seconds" \
          -timeout=20 -rss_limit_mb=4096 -artifact_prefix="$BUILD_DIR/findings/$target/" \
          >"$BUILD_DIR/findings/$target.log" 2>&1; then
        echo "stoke.sh: $target found a problem: $BUILD_DIR/findings/$target.log" >&2
        failed=1
      fi
      tail -n 2 "$BUILD_DIR/findings/$target.log"
    done <"$BUILD_DIR/fuzz_seeds.txt"
    exit $failed
    ;;
  ""|-h|--help|help)
    usage
    ;;
  *)
    echo "stoke.sh: unknown command '$cmd'" >&2
    usage >&2
    exit 2
    ;;
esac
