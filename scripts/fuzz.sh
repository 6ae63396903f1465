#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a
# bounded time (SECONDS_PER_TARGET, default 60) from the committed seed corpus
# in fuzz/corpus/<target>/. Crash inputs land in fuzz/regressions/<target>/,
# where the test suite (test_fuzz) replays them; keep them once fixed.
# Not part of CI: run by hand. Usage: scripts/fuzz.sh [target ...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build-fuzz}
secs=${SECONDS_PER_TARGET:-60}
"$root/scripts/install-deps.sh" clang libclang-rt-14-dev
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DINVJAC_FUZZ=ON -DINVJAC_BUILD_TESTS=OFF -DINVJAC_BUILD_APPS=OFF -DINVJAC_BUILD_BENCH=OFF \
  -DINVJAC_WITH_VISP=OFF >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(camera_json calibration target_json scenario_json csv groundtruth_csv poses_csv track_file tracker_model)
fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
summary=()
for t in "${targets[@]}"; do
  work=$(mktemp -d)
  cp -r "$root/fuzz/corpus/$t/." "$work/" 2>/dev/null || true
  mkdir -p "$root/fuzz/regressions/$t"
  log="$build/fuzz_$t.log"
  echo "fuzz: $t for ${secs}s" >&2
  status=ok
  "$build/fuzz/fuzz_$t" "$work" -max_total_time="$secs" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$root/fuzz/regressions/$t/" -print_final_stats=1 >"$log" 2>&1 || status=FOUND
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  summary+=("$t: $runs executions, $status")
  rm -rf "$work"
done
printf '%s\n' "${summary[@]}"
