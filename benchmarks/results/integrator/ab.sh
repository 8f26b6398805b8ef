#!/bin/bash
# Paired timing of the shear step (throughput_case.py's shear-quick case) on a copy of a shear
# run's checkpoint, in one checkout: YADE's linear stack ("yade", unreinforced scenes only),
# the package's stack with YADE's NewtonIntegrator ("newton") and the package's stack as its
# engine lists build it, with ClumpNewtonIntegrator ("package"); in rounds that alternate the
# order, at each thread count, the machine's campaign jobs (campaign_job.py) and their batch runner paused meanwhile.
# Prints "threads round stack seconds_per_step newton_ms_per_step".
#   RUN=DIR [STACKS="yade newton package"] [ROUNDS=3] [THREADS="1 2"] [STEPS=300] benchmarks/results/integrator/ab.sh
set -e
cd "$(dirname "$0")/../../.."
RUN=${RUN:?a shear run folder holding checkpoint.yade.gz and state.json}
STACKS=${STACKS:-yade newton package}; ROUNDS=${ROUNDS:-3}; THREADS=${THREADS:-1 2}; STEPS=${STEPS:-300}
D=$(mktemp -d)
cp "$RUN/checkpoint.yade.gz" "$D/scene.yade.gz"; cp "$RUN/checkpoint.yade.gz.json" "$D/scene.yade.gz.json"
rho=$(python3 -c "import json; print(json.load(open('$RUN/state.json'))['density_kg_m3'])")
PIDS=$(pgrep -f "campaign_job.py|yade-[0-9.]*-batch" | tr "\n" " " || true)   # the batch runner too: it would start the next job
[ -n "$PIDS" ] && kill -STOP $PIDS
trap '[ -n "$PIDS" ] && kill -CONT $PIDS; rm -rf "$D"' EXIT
for t in $THREADS; do
  for r in $(seq 1 "$ROUNDS"); do
    order=$STACKS; [ $((r % 2)) = 0 ] && order=$(echo $STACKS | tr ' ' '\n' | tac | tr '\n' ' ')
    for st in $order; do
      case $st in yade) a='"stack": "yade"';; newton) a='"stack": "package", "integrator": "yade"';; package) a='"stack": "package"';; esac
      scripts/yade -j"$t" -n -x benchmarks/throughput_case.py shear-quick "{\"scene\": \"$D/scene.yade.gz\", \"sample\": \"$RUN\", $a, \"steps\": $STEPS, \"blocks\": 3, \"warmup\": 100, \"density_kg_m3\": $rho}" 2>/dev/null \
        | grep RESULT | python3 -c "
import sys, json; d = json.loads(sys.stdin.read()[7:])
print('$t', '$r', '$st', '%.5f' % d['seconds_per_step'], '%.3f' % (d['engine_ns_per_step'].get('newton', float('nan')) / 1e6), d['integrator'], flush=True)"
    done
  done
done
