#!/usr/bin/env bash
# The scale corpus (issue #15, figures in docs/benchmarks.md): eight room kinds (office, meeting
# room, kitchen-diner, living room, bedroom, sparse, cluttered, non-standard furniture only),
# heights drawn from measured spreads apart from the priors, each room as a camera-less scan with
# a partial ceiling and as the scan with its cameras, against the plain per-class oracle.
# Usage: bench/scale_corpus.sh [BUILD_DIR] [ROOMS_PER_KIND] [FIRST_SEED]
set -euo pipefail
build=${1:-build}
per_kind=${2:-8}
first=${3:-1}
bin="$build/bench/bench_scale_corpus"
[ -x "$bin" ] || { echo "bench_scale_corpus not built in $build (cmake --build $build --target bench_scale_corpus)" >&2; exit 6; }
"$bin" "$per_kind" "$first" 0.03
