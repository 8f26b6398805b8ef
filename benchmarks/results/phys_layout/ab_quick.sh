#!/bin/bash
# Paired timing of the quick shear step (throughput_case.py's shear-quick case): the
# package's stack in the checkout OLD and in NEW, each on a consolidated scene of its own
# build (throughput_case.py consolidate; OLD_SCENE, NEW_SCENE) of the same prepared sample
# (a shear run's folder of each build: OLD_SAMPLE, NEW_SAMPLE), and YADE's linear stack (in
# NEW), in alternating rounds; prints "round who seconds_per_step".
# Usage: OLD=DIR NEW=DIR OLD_SCENE=F NEW_SCENE=F OLD_SAMPLE=DIR NEW_SAMPLE=DIR ab_quick.sh [rounds] [threads]
R=${1:-3}; T=${2:-1}
: "${OLD:?}" "${NEW:?}" "${OLD_SCENE:?}" "${NEW_SCENE:?}" "${OLD_SAMPLE:?}" "${NEW_SAMPLE:?}"
rho=$(python3 -c "import json; print(json.load(open('$NEW_SAMPLE/state.json'))['density_kg_m3'])")
for k in $(seq 1 "$R"); do
  for who in old new yade; do
    case $who in old) d=$OLD; st=package; sc=$OLD_SCENE; sa=$OLD_SAMPLE;;
                 new) d=$NEW; st=package; sc=$NEW_SCENE; sa=$NEW_SAMPLE;;
                 yade) d=$NEW; st=yade; sc=$NEW_SCENE; sa=$NEW_SAMPLE;; esac
    s=$(cd "$d" && scripts/yade -j"$T" -n -x benchmarks/throughput_case.py shear-quick "{\"scene\": \"$sc\", \"sample\": \"$sa\", \"stack\": \"$st\", \"steps\": 300, \"blocks\": 3, \"density_kg_m3\": $rho}" 2>&1 | grep -o '"seconds_per_step": [0-9.e-]*' | cut -d' ' -f2)
    echo "$k $who $s"
  done
done
