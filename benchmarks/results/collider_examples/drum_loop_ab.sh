#!/bin/bash
# DEM2020's rotating drum (throughput_case.py yade-dem2020-drum) with each collider (YADE's
# InsertionSortCollider, "yade"; VerletInsertionSortCollider, "verlet") and each interaction
# loop (YADE's InteractionLoop, "yade"; PrefetchingInteractionLoop, "package"), 1 thread,
# ROUNDS rounds of the four in one order, the machine's campaign jobs paused meanwhile.
# Prints "round collider loop seconds_per_step classes, then the four costliest engines' ms per step".
#   [ROUNDS=3] benchmarks/results/collider_examples/drum_loop_ab.sh > drum_loop_ab.txt
set -e
cd "$(dirname "$0")/../../.."
SRC=$(ls -d "$HOME"/.cache/yade-geogrid/src/patched-*/trunk-2025.2.0 | head -1)
PIDS=$(pgrep -f "campaign_job.py|yade-[0-9.]*-batch" | tr "\n" " " || true)
[ -n "$PIDS" ] && kill -STOP $PIDS
trap '[ -n "$PIDS" ] && kill -CONT $PIDS' EXIT
for r in $(seq 1 "${ROUNDS:-3}"); do
  for c in "yade yade" "verlet yade" "verlet package" "yade package"; do
    set -- $c
    scripts/yade -j1 -n -x benchmarks/throughput_case.py yade-dem2020-drum \
      "{\"yade_source\": \"$SRC\", \"steps\": 200, \"blocks\": 3, \"collider\": \"$1\", \"loop\": \"$2\"}" 2>/dev/null \
      | grep RESULT | python3 -c "
import sys, json; d = json.loads(sys.stdin.read()[7:]); e = d['engine_ns_per_step']
print('$r', '$1', '$2', '%.5f' % d['seconds_per_step'], d['collider'], d['loop'],
      ' '.join('%s=%.2f' % (k, v / 1e6) for k, v in sorted(e.items(), key=lambda x: -x[1])[:4]), flush=True)"
  done
done
