#!/usr/bin/env bash
# check_style.sh SOURCE_DIR: every C++, header and kernel line of the tree is at most 120 columns
# (the house style, .clang-format). Lists each longer line and exits 1; run by ctest as `style`.
set -euo pipefail
cd "$1"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files '*.cpp' '*.h' '*.cl')
else
  files=$(find app benchmarks kernels render solver tests -name '*.cpp' -o -name '*.h' -o -name '*.cl')
fi
bad=$(echo "$files" | xargs -r awk 'length($0) > 120 { print FILENAME ":" FNR ": " length($0) " columns" }')
if [ -n "$bad" ]; then
  echo "check_style: lines over 120 columns (wrap them; clang-format --lines=N:N FILE does it for code):" >&2
  echo "$bad" >&2
  exit 1
fi
