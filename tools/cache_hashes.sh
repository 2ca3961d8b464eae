#!/usr/bin/env bash
# cache_hashes.sh: simulate the shipped gas and fire scenes on both backends and print a SHA-256 per
# cache file, so that a refactoring that must not change behaviour can be checked byte for byte:
#   tools/cache_hashes.sh [FRAMES] > before.txt   ... change ...   tools/cache_hashes.sh > after.txt; diff
# FRAMES defaults to 1-12. Needs build/stoke; uses a temporary folder for the runs.
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${1:-1-12}
STOKE=${STOKE:-build/stoke}
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$(pwd)/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for scene in scenes/*.json; do
  # Liquids are outside the byte-identity promise (their CG stopping test may change).
  if grep -q '"liquid"' "$scene"; then continue; fi
  # Sparse scenes run on the cpu backend only so far, and tall_plume's 1024^3 box is far too slow here.
  if grep -q '"sparse": true' "$scene"; then continue; fi
  name=$(basename "$scene" .json)
  for backend in cpu opencl; do
    out="$WORK/$backend/$name"
    "$STOKE" sim "$scene" --out "$out" --frames "$FRAMES" --backend "$backend" --threads 2 -q
    (cd "$out/cache" && sha256sum -- *.vdb | sed "s|^|$backend $name |")
  done
done
