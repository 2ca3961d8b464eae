#!/usr/bin/env bash
# The long-run check of docs/reliability.md (outside ctest: it runs for many minutes). For each
# backend it simulates the campfire at a coarse voxel size for FRAMES frames twice: straight through
# in one process, and in chunks of EVERY frames, each chunk a new process that resumes from the last
# one's checkpoint. It passes when
#   - every cache frame of the chunked run has the same bytes as the straight run's, and
#   - the straight run's peak RSS (stats.jsonl `peak_rss_mb`) at its last frame is within 5% of its
#     value at frame EVERY: memory does not grow over a long run.
#
#   tests/soak/campfire_soak.sh [--frames 2000] [--every 100] [--backends cpu,opencl]
#                               [--voxel 0.05] [--out /tmp/stoke_soak] [--stoke build/stoke]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
FRAMES=2000 EVERY=100 BACKENDS=cpu,opencl VOXEL=0.05 OUT=/tmp/stoke_soak STOKE=$ROOT/build/stoke
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) FRAMES=$2; shift 2 ;;
    --every) EVERY=$2; shift 2 ;;
    --backends) BACKENDS=$2; shift 2 ;;
    --voxel) VOXEL=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --stoke) STOKE=$2; shift 2 ;;
    *) echo "campfire_soak.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ -x "$STOKE" ] || { echo "campfire_soak.sh: no stoke binary at $STOKE (./stoke.sh build)" >&2; exit 2; }
mkdir -p "$OUT"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$OUT/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"

# The campfire, coarser and longer; the substitutions are checked, so a changed scene file fails
# loudly instead of soaking the wrong scene.
SCENE=$OUT/campfire_soak.json
sed -e "s/\"voxel_size\": 0.025/\"voxel_size\": $VOXEL/" -e "s/\"end_frame\": [0-9]*/\"end_frame\": $FRAMES/" \
  -e 's/"name": "campfire"/"name": "soak"/' "$ROOT/scenes/campfire.json" >"$SCENE"
grep -q "\"voxel_size\": $VOXEL" "$SCENE" && grep -q "\"end_frame\": $FRAMES" "$SCENE" || {
  echo "campfire_soak.sh: could not set voxel_size and end_frame in scenes/campfire.json" >&2; exit 2; }

peak_at() {  # peak_at STATS FRAME: the peak_rss_mb of that frame's line
  grep "\"frame\":$2," "$1" | grep -o '"peak_rss_mb":[0-9.]*' | cut -d: -f2
}

status=0
for backend in ${BACKENDS//,/ }; do
  dir=$OUT/$backend
  rm -rf "$dir"
  start=$(date +%s)
  "$STOKE" sim "$SCENE" --backend "$backend" --out "$dir/straight" --quiet
  straight_s=$(( $(date +%s) - start ))
  for (( a = 1; a <= FRAMES; a += EVERY )); do
    b=$(( a + EVERY - 1 > FRAMES ? FRAMES : a + EVERY - 1 ))
    resume=(); [ "$a" -gt 1 ] && resume=(--resume)
    "$STOKE" sim "$SCENE" --backend "$backend" --out "$dir/chunked" --frames "1-$b" "${resume[@]}" --quiet
  done
  differ=0
  for f in "$dir"/straight/cache/*.vdb; do
    cmp -s "$f" "$dir/chunked/cache/$(basename "$f")" || { echo "  differs: $(basename "$f")"; differ=$(( differ + 1 )); }
  done
  frames=$(ls "$dir"/straight/cache/*.vdb | wc -l)
  rss_early=$(peak_at "$dir/straight/stats.jsonl" "$EVERY")
  rss_last=$(peak_at "$dir/straight/stats.jsonl" "$FRAMES")
  growth=$(awk -v a="$rss_early" -v b="$rss_last" 'BEGIN { printf "%.1f", 100 * (b - a) / a }')
  echo "campfire_soak.sh: $backend: $frames frames in ${straight_s} s straight; $differ of them differ after" \
       "$(( (FRAMES + EVERY - 1) / EVERY - 1 )) resumes; peak RSS ${rss_early} MB at frame $EVERY," \
       "${rss_last} MB at frame $FRAMES (${growth}%)"
  if [ "$differ" -ne 0 ] || [ "$frames" -ne "$FRAMES" ] || \
     awk -v g="$growth" 'BEGIN { exit !(g > 5.0) }'; then
    echo "campfire_soak.sh: $backend FAILED" >&2
    status=1
  fi
done
exit $status
