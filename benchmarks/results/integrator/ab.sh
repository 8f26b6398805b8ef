#!/bin/bash
# Paired timing of the shear step (throughput_case.py's shear-quick case) on a copy of a shear
# run's checkpoint, or (HEXA=radius in m) of the harness's regular packing (its hexa case),
# in one checkout: YADE's linear stack ("yade", unreinforced scenes only),
# the package's stack with YADE's NewtonIntegrator ("newton"), the package's stack with YADE's
# InteractionLoop ("yadeloop") and the package's stack as its engine lists build it, with
# ClumpNewtonIntegrator and PrefetchingInteractionLoop ("package"), and the package's law on YADE's
# collider (at its default verletDist), loop and integrator ("old": the stack before this
# package's three engines); in rounds that alternate the
# order, at each thread count, the machine's campaign jobs (campaign_job.py) and their batch runner paused meanwhile.
# Prints "threads round stack seconds_per_step newton_ms_per_step integrator loop loop_ms_per_step".
#   RUN=DIR [STACKS="yade newton package"] [ROUNDS=3] [THREADS="1 2"] [STEPS=300] benchmarks/results/integrator/ab.sh
#   HEXA=0.0055 [STACKS=...] ... benchmarks/results/integrator/ab.sh
set -e
cd "$(dirname "$0")/../../.."
STACKS=${STACKS:-yade newton package}; ROUNDS=${ROUNDS:-3}; THREADS=${THREADS:-1 2}; STEPS=${STEPS:-300}
D=$(mktemp -d)
if [ -n "$HEXA" ]; then
  scene=(hexa "\"radius_m\": $HEXA")
else
  RUN=${RUN:?a shear run folder holding checkpoint.yade.gz and state.json (or HEXA=radius)}
  cp "$RUN/checkpoint.yade.gz" "$D/scene.yade.gz"; cp "$RUN/checkpoint.yade.gz.json" "$D/scene.yade.gz.json"
  rho=$(python3 -c "import json; print(json.load(open('$RUN/state.json'))['density_kg_m3'])")
  scene=(shear-quick "\"scene\": \"$D/scene.yade.gz\", \"sample\": \"$RUN\", \"density_kg_m3\": $rho, \"warmup\": 100")
fi
PIDS=$(pgrep -f "campaign_job.py|yade-[0-9.]*-batch" | tr "\n" " " || true)   # the batch runner too: it would start the next job
[ -n "$PIDS" ] && kill -STOP $PIDS
trap '[ -n "$PIDS" ] && kill -CONT $PIDS; rm -rf "$D"' EXIT
for t in $THREADS; do
  for r in $(seq 1 "$ROUNDS"); do
    order=$STACKS; [ $((r % 2)) = 0 ] && order=$(echo $STACKS | tr ' ' '\n' | tac | tr '\n' ' ')
    for st in $order; do
      case $st in yade) a='"stack": "yade"';; newton) a='"stack": "package", "integrator": "yade"';; yadeloop) a='"stack": "package", "loop": "yade"';; old) a='"stack": "package", "collider": "yade", "loop": "yade", "integrator": "yade"';; package) a='"stack": "package"';; esac
      scripts/yade -j"$t" -n -x benchmarks/throughput_case.py "${scene[0]}" "{${scene[1]}, $a, \"steps\": $STEPS, \"blocks\": 3}" 2>/dev/null \
        | grep RESULT | python3 -c "
import sys, json; d = json.loads(sys.stdin.read()[7:])
print('$t', '$r', '$st', '%.5f' % d['seconds_per_step'], '%.3f' % (d['engine_ns_per_step'].get('newton', float('nan')) / 1e6), d['integrator'], d['loop'], '%.3f' % (sum(v for k, v in d['engine_ns_per_step'].items() if k.endswith('InteractionLoop')) / 1e6), flush=True)"
    done
  done
done
