#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer under AddressSanitizer, FUZZ_SECONDS (default 60) each, and
# the command line ("cli": FUZZ_CLI_RUNS argument vectors, default 10000, through the release
# build's fuzz_cli). Prints one line per target: executions, corpus size, and whether it ran clean.
# Crash inputs, if any, are kept in bench/out/fuzz/<target>/ for reproduction (the CLI's findings
# in bench/out/fuzz/cli/findings.txt, as shell command lines).
# Usage: bench/fuzz.sh [TARGET ...]   (default: all readers, then cli)
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${FUZZ_SECONDS:-60}
B=build-fuzz
OUT=bench/out/fuzz
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(cameras_bin images_bin points3d_bin model_text ply xyz pcd database cli)
status=0
if [[ " ${TARGETS[*]} " == *" cli "* ]]; then
  cmake --build build --target fuzz_cli >/dev/null
  mkdir -p "$OUT"
  set +e
  build/bench/fuzz_cli --runs "${FUZZ_CLI_RUNS:-10000}" --out "$OUT/cli" | tee "$OUT/cli.txt"
  rc=${PIPESTATUS[0]}
  set -e
  [ "$rc" -eq 0 ] || status=1
  rest=()
  for t in "${TARGETS[@]}"; do [ "$t" = cli ] || rest+=("$t"); done
  TARGETS=("${rest[@]}")
  [ ${#TARGETS[@]} -gt 0 ] || exit $status
fi
cmake -S . -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DMETRICSFM_FUZZ=ON >/dev/null
cmake --build "$B" -j "$(nproc)" >/dev/null
rm -rf "$OUT/seeds"
"$B/bench/fuzz/fuzz_make_seeds" "$OUT/seeds" >/dev/null
printf '%-14s %12s %8s %s\n' target executions corpus result
for t in "${TARGETS[@]}"; do
  rm -rf "$OUT/$t"
  mkdir -p "$OUT/$t/corpus" "$OUT/$t/artifacts"
  cp "$OUT/seeds/$t/"* "$OUT/$t/corpus/" 2>/dev/null || true
  set +e
  ASAN_OPTIONS=detect_leaks=1 "$B/bench/fuzz/fuzz_$t" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=2048 \
    -artifact_prefix="$OUT/$t/artifacts/" "$OUT/$t/corpus" >"$OUT/$t/log.txt" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$OUT/$t/log.txt" | grep -o '[0-9]*$' || true)
  [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$OUT/$t/log.txt" | tail -1 | tr -d '#')
  corpus=$(ls "$OUT/$t/corpus" | wc -l)
  if [ $rc -eq 0 ]; then result=clean; else result="FAILED (rc $rc, see $OUT/$t/log.txt)"; status=1; fi
  printf '%-14s %12s %8s %s\n' "$t" "${execs:-?}" "$corpus" "$result"
done
exit $status
