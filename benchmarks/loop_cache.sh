#!/usr/bin/env bash
# The interaction loop of one scene of benchmarks/throughput.py, YADE's linear stack against
# this package's, in machine instructions and cache misses counted by valgrind's callgrind
# with its cache simulation (32 KiB 8-way first-level data cache, 1 MiB 16-way last level,
# 64-byte lines): repeatable whatever else the machine runs, where timings drift.
# Usage: benchmarks/loop_cache.sh [radius_mm] [steps]   (default 5.5 mm spheres, 5 steps)
# Each stack builds the same regular packing (throughput_case.py's hexa scene), runs 100
# warm-up steps and `steps` more; the counts cover InteractionLoop::action over all of them.
# Prints, per stack: the loop's instructions, first-level read and write misses and
# last-level read misses, and the same for the functions that cost most.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/build/yade.env"
command -v valgrind >/dev/null || { echo "valgrind is needed (apt-get install valgrind)" >&2; exit 1; }
radius_mm=${1:-5.5}; steps=${2:-5}
libdir=$(ls -d "$YADE_PREFIX"/lib/*/yade-*)
out=$(mktemp -d)
for stack in yade package; do
  args="{\"radius_m\": $(awk -v r="$radius_mm" 'BEGIN { print r / 1000 }'), \"stack\": \"$stack\", \"steps\": $steps, \"blocks\": 1, \"warmup\": 100}"
  env PATH=/usr/bin:/bin PYTHONPATH="$here/py:$libdir/py" OMP_NUM_THREADS=1 \
    valgrind --tool=callgrind --cache-sim=yes --D1=32768,8,64 --LL=1048576,16,64 \
    --callgrind-out-file="$out/$stack.cg" "--toggle-collect=yade::InteractionLoop::action()" \
    /usr/bin/python3 -c "import sys, yade; sys.argv = ['throughput_case.py', 'hexa', '$args']; exec(open('$here/benchmarks/throughput_case.py').read())" \
    > "$out/$stack.log" 2>&1 || { tail -n 20 "$out/$stack.log" >&2; exit 1; }
  echo "== $stack stack: $(grep -o '"n_contacts": [0-9]*' "$out/$stack.log"), $(grep -o '"potential": [0-9]*' "$out/$stack.log") (after the warm-up)"
  echo "   Ir  D1 read misses  D1 write misses  LL read misses  function (the loop inclusive, then each function's own)"
  callgrind_annotate --inclusive=yes --show=Ir,D1mr,D1mw,DLmr "$out/$stack.cg" | grep -m1 "InteractionLoop::action() \[" \
    | sed -E 's/ \([^)]*%\)//g; s/\?\?\?://; s/ \[\/.*//'
  callgrind_annotate --show=Ir,D1mr,D1mw,DLmr "$out/$stack.cg" | grep -v thunk | grep -E "^ *[0-9,]+ \(" | sed -n 2,9p \
    | sed -E 's/ \([^)]*%\)//g; s/\?\?\?://; s/ \[\/.*//; s/\((boost|yade::State|int|Eigen)[^)]*\)//g' | cut -c1-160
done
rm -rf "$out"
