#!/usr/bin/env bash
# Machine instructions per step of a throughput_case.py scene under each stack, counted by
# valgrind's callgrind over Scene::moveToNextTimeStep (every engine of each step, warm-up
# included): deterministic for the same binaries and inputs, whatever else the machine is
# doing. Prints, per stack, the instructions per step and the costliest functions (own
# instructions, per step).
# Usage: benchmarks/step_instructions.sh [radius_m] [steps] [stacks]
#   default: the regular packing of 5.5 mm spheres (throughput_case.py hexa), 20 steps after
#   20 of warm-up, stacks "yade package" (YADE's linear stack, this package's)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/build/yade.env"
command -v valgrind >/dev/null || { echo "valgrind is needed (apt-get install valgrind)" >&2; exit 1; }
radius=${1:-0.0055}; steps=${2:-20}; stacks=${3:-yade package}
libdir=$(ls -d "$YADE_PREFIX"/lib/*/yade-*)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for st in $stacks; do
  env PATH=/usr/bin:/bin PYTHONPATH="$here/py:$libdir/py" OMP_NUM_THREADS=1 \
    valgrind --tool=callgrind --callgrind-out-file="$out/$st.out" "--toggle-collect=yade::Scene::moveToNextTimeStep()" \
    /usr/bin/python3 -c "
import sys, json
sys.argv = ['$here/benchmarks/throughput_case.py', 'hexa', json.dumps(dict(radius_m=$radius, stack='$st', steps=$steps, blocks=1, warmup=$steps))]
import yade
exec(open(sys.argv[0]).read())" > "$out/$st.log" 2>&1 || { tail -20 "$out/$st.log" >&2; exit 1; }
  callgrind_annotate "$out/$st.out" > "$out/$st.self" 2>/dev/null
  callgrind_annotate --inclusive=yes "$out/$st.out" > "$out/$st.incl" 2>/dev/null
  total=$(grep -m1 "PROGRAM TOTALS" "$out/$st.self" | awk '{gsub(",", "", $1); print $1}')
  contacts=$(grep -o '"n_contacts": [0-9]*' "$out/$st.log" | grep -o '[0-9]*$')
  # the collider's first full search (InsertionSortCollider::findOverlaps, YADE's, the same in
  # every stack) runs once, in the first step: left out of the figure per step
  first=$(grep -m1 "findOverlaps" "$out/$st.incl" | awk '{gsub(",", "", $1); print $1}')
  echo "$st: $(( (total - ${first:-0}) / (2 * steps) )) instructions per step without the first full search ($((2 * steps)) steps, $contacts contacts at the end; with it $(( total / (2 * steps) )))"
  sed -n '/file:function/,$p' "$out/$st.self" | sed -n '3,12p' \
    | awk -v n=$((2 * steps)) '{c = $1; gsub(",", "", c); f = $0; sub(/^ *[0-9,]+ +\([^)]*\) +/, "", f); sub(/^[^:]*:/, "", f); sub(/[( ].*/, "", f); printf "  %12d  %s\n", c / n, f}'
done
