#!/usr/bin/env bash
# Builds the `fuzz` preset (clang, libFuzzer, ASan + UBSan) and runs every fuzz
# target listed in build/fuzz/fuzz_targets.txt for SECONDS each (default 60).
# Corpora persist in build/fuzz/corpus/<target> (seeded from tests/fuzz/seeds/<target>
# and, for the configuration loader, config/*.yaml); crash inputs are written to
# build/fuzz/artifacts/<target>/ and logs to build/fuzz/logs/<target>.log.
# Exit status: 0 when no target found a crash, 1 otherwise.
set -euo pipefail

seconds="${1:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bdir="$root/build/fuzz"

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "${CARENAV_FUZZ_JOBS:-2}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

status=0
while IFS=$'\t' read -r name exe; do
  [ -n "$name" ] || continue
  corpus="$bdir/corpus/$name"
  artifacts="$bdir/artifacts/$name/"
  log="$bdir/logs/$name.log"
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  seeds=()
  [ -d "tests/fuzz/seeds/$name" ] && seeds+=("tests/fuzz/seeds/$name")
  if [ "$name" = fuzz_config_loader ]; then
    mkdir -p "$bdir/seeds/$name"
    cp config/*.yaml "$bdir/seeds/$name/" 2>/dev/null || true
    seeds+=("$bdir/seeds/$name")
  fi
  echo "run-fuzz: $name for ${seconds} s"
  rc=0
  "$exe" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$corpus" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  execs="$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')"
  units="$(find "$corpus" -type f | wc -l)"
  if [ "$rc" -ne 0 ]; then
    status=1
    echo "run-fuzz: $name CRASHED (exit $rc) after ${execs:-?} executions; log $log"
    grep -E 'ERROR: |SUMMARY: |runtime error|Test unit written|deadly signal|uncaught' "$log" | head -20 || true
  else
    echo "run-fuzz: $name ok: ${execs:-?} executions, corpus $units units"
  fi
done <"$bdir/fuzz_targets.txt"
exit "$status"
