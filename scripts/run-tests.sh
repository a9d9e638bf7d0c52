#!/usr/bin/env bash
# Builds carenav with warnings as errors and runs every test (unit, integration,
# determinism, allocation), then builds the concurrent parts under ThreadSanitizer
# and runs their stress tests. Extra arguments go to the first ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs="$(nproc)"

cmake --preset ci >/dev/null
cmake --build --preset ci -j "$jobs"
ctest --preset ci -j "$jobs" "$@"

# Queues, mailboxes and the threaded controller under TSan (label "stress"). The
# options apply to the build too: gtest discovery runs the binaries.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target test_rt_stress test_realtime
ctest --preset tsan -L stress
