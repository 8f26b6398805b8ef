#!/bin/bash
# Paired timing: hexa 5.5 mm packing, old plugin (wt-runs) vs new (main), YADE's stack as reference; alternating rounds
R=${1:-4}; r=${2:-0.0055}; T=${3:-1}
for k in $(seq 1 $R); do
  for who in old new yade; do
    case $who in old) d=/work/wt-runs; st=package;; new) d=/work/main; st=package;; yade) d=/work/main; st=yade;; esac
    s=$(cd $d && scripts/yade -j$T -n -x benchmarks/throughput_case.py hexa "{\"radius_m\": $r, \"stack\": \"$st\", \"steps\": 100, \"blocks\": 3}" 2>&1 | grep -o '"seconds_per_step": [0-9.e-]*' | cut -d' ' -f2)
    echo "$k $who $s"
  done
done
