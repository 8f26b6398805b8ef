#!/bin/bash
# Paired timing of a regular packing (throughput_case.py's hexa scene): the package's stack
# in the checkout OLD (the build before a change) and in NEW (after it), and YADE's linear
# stack (in NEW), in alternating rounds; prints "round who seconds_per_step".
# Usage: OLD=DIR NEW=DIR ab_hexa.sh [rounds] [radius_m] [threads]
R=${1:-4}; r=${2:-0.0055}; T=${3:-1}
: "${OLD:?set OLD to the checkout of the build before}" "${NEW:?set NEW to the checkout of the build after}"
for k in $(seq 1 "$R"); do
  for who in old new yade; do
    case $who in old) d=$OLD; st=package;; new) d=$NEW; st=package;; yade) d=$NEW; st=yade;; esac
    s=$(cd "$d" && scripts/yade -j"$T" -n -x benchmarks/throughput_case.py hexa "{\"radius_m\": $r, \"stack\": \"$st\", \"steps\": 100, \"blocks\": 3}" 2>&1 | grep -o '"seconds_per_step": [0-9.e-]*' | cut -d' ' -f2)
    echo "$k $who $s"
  done
done
