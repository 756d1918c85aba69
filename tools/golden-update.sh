#!/bin/sh
# tools/golden-update.sh - `make golden-update`: rewrite tests/golden/ on
# purpose, from the current code, so a numeric change of the pipeline shows
# up in `git diff tests/golden/` and is committed deliberately.
#
# It builds build/tests/test_golden and runs it with SKELTRACK_GOLDEN_UPDATE=1,
# which generates the golden cases (sheep 3 s 300 Hz seed 7777 --init oracle,
# human 5 s 100 Hz seed 7778 --init tpose) and writes their kept outputs
# instead of comparing them; then it runs the test again to check the new
# files (and same-run determinism), and prints the diff summary.
#
# Environment: BUILD (build), MAKE (make).
set -eu
cd "$(dirname "$0")/.."
B=${BUILD:-build}
MK=${MAKE:-make}
unset MAKEFLAGS MFLAGS MAKELEVEL || true
"$MK" --no-print-directory BUILD="$B" "$B/tests/test_golden"
mkdir -p tests/golden
echo "golden-update: regenerating tests/golden/"
SKELTRACK_GOLDEN_UPDATE=1 SKELTRACK_GOLDEN_DIR=tests/golden BUILD="$B" "$B/tests/test_golden"
echo "golden-update: checking the new files"
SKELTRACK_GOLDEN_DIR=tests/golden BUILD="$B" "$B/tests/test_golden" >/dev/null
if command -v git >/dev/null 2>&1 && git rev-parse --git-dir >/dev/null 2>&1; then
    echo "golden-update: changes against the last commit (review, then commit tests/golden/):"
    git --no-pager diff --stat -- tests/golden/ || true
    git status --short -- tests/golden/ || true
fi
du -cb tests/golden/* | tail -n 1 | awk '{ printf "golden-update: %d bytes kept\n", $1 }'
