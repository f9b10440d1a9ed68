#!/bin/sh
# Nearest-neighbour distances both ways, 1 M against 1 M points (issue #7 target: <= 5 s on 2
# cores). Usage: bench/eval_distances.sh [BUILD_DIR] [N]; runs on 1 and 2 threads, 3 times each.
set -e
BUILD=${1:-build}
N=${2:-1000000}
BIN="$BUILD/bench/bench_eval_distances"
[ -x "$BIN" ] || { echo "build $BIN first: cmake --build $BUILD --target bench_eval_distances" >&2; exit 1; }
for threads in 1 2; do
  for run in 1 2 3; do "$BIN" "$N" "$threads"; done
done
