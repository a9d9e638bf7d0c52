#!/usr/bin/env bash
# The main job: builds carenav and drives the simulated robot through the ward to
# its goal among walking people, through the real runtime (threads, queues, the
# fixed 10 Hz planner) paced at wall-clock speed. Writes out/demo/summary.json and
# out/demo/summary.png. Extra arguments go to carenav (e.g. --fast, --seed 7).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target carenav
mkdir -p out/demo
exec build/release/rt/carenav --config config/sim.yaml --summary out/demo/summary.json --realtime "$@"
