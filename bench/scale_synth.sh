#!/usr/bin/env bash
# Scale stage on synthetic rooms through align + segment (docs/scale.md records the figures):
# exact heights (no distractors) and heights drawn from the priors with distractors, against
# the oracle (the same priors on the true object heights). Usage: bench/scale_synth.sh [BUILD_DIR] [ROOMS]
set -euo pipefail
build=${1:-build}
rooms=${2:-20}
bin="$build/bench/bench_scale_synth"
[ -x "$bin" ] || { echo "bench_scale_synth not built in $build (cmake --build $build --target bench_scale_synth)" >&2; exit 6; }
"$bin" exact "$rooms" 1 0.03 | tail -1
"$bin" drawn "$rooms" 101 0.03 | tail -1
