#!/bin/bash
# Paired timing: quick shear step, old plugin (wt-runs, its own consolidated scene) vs new (main), YADE's stack as reference
R=${1:-3}; T=${2:-1}
for k in $(seq 1 $R); do
  for who in old new yade; do
    case $who in old) d=/work/wt-runs; st=package; sc=/work/exp/quick_consolidated_old.yade.gz; sa=/work/runs/quick/none_6.7kPa_s1;;
                 new) d=/work/main; st=package; sc=/work/exp/quick_consolidated_new.yade.gz; sa=/work/exp/main-quick-s1;;
                 yade) d=/work/main; st=yade; sc=/work/exp/quick_consolidated_new.yade.gz; sa=/work/exp/main-quick-s1;; esac
    s=$(cd $d && scripts/yade -j$T -n -x benchmarks/throughput_case.py shear-quick "{\"scene\": \"$sc\", \"sample\": \"$sa\", \"stack\": \"$st\", \"steps\": 300, \"blocks\": 3, \"density_kg_m3\": 2350.0}" 2>&1 | grep -o '"seconds_per_step": [0-9.e-]*' | cut -d' ' -f2)
    echo "$k $who $s"
  done
done
