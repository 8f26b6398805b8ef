#!/bin/bash
# The quick TG3 step: the package's stack against the same with YADE's collider at its default
# verletDist (the stack before the package's collider), on a copy of a campaign TG3 test's
# checkpoint, at 1 and 2 threads, two rounds of package, isc, isc, package each, the campaign's
# jobs paused (SIGSTOP) meanwhile.
#   RUN=DIR [YADE=the yade that saved the checkpoint] benchmarks/results/step_profile/ab_tg3.sh
# prints: threads, round, stack, seconds per step (fastest of 3 blocks of 100 steps), spheres,
# collider, interactions
set -e
cd "$(dirname "$0")/../../.."
RUN=${RUN:?the TG3 run folder holding checkpoint.yade.gz and state.json}
D=$(mktemp -d)
cp $RUN/checkpoint.yade.gz $D/scene.yade.gz; cp $RUN/checkpoint.yade.gz.json $D/scene.yade.gz.json
dens=$(python3 -c "import json; print(json.load(open('$RUN/state.json'))['density_kg_m3'])")
PIDS=$(pgrep -f campaign_job.py | tr '\n' ' ')
kill -STOP $PIDS
trap "kill -CONT $PIDS" EXIT
for t in 1 2; do
 for r in 1 2; do
  for st in package isc isc package; do
   [ $st = isc ] && extra=', "collider": "yade"' || extra=''
   ${YADE:-scripts/yade} -j$t -n -x benchmarks/throughput_case.py shear-quick "{\"scene\": \"$D/scene.yade.gz\", \"sample\": \"$RUN\", \"steps\": 100, \"blocks\": 3, \"warmup\": 50, \"density_kg_m3\": $dens, \"stack\": \"package\"$extra}" 2>/dev/null | grep RESULT | python3 -c "
import sys,json; d=json.loads(sys.stdin.read()[7:]); print('$t', '$r', '$st', d['seconds_per_step'], d['n_spheres'], d.get('collider'), d['interactions']['total'] if 'interactions' in d else '', flush=True)"
  done
 done
done
