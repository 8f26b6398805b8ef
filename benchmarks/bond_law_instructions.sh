#!/usr/bin/env bash
# Deterministic companion of bond_law_cost.py: machine instructions per bonded interaction
# per step of each law's go(), counted by valgrind's callgrind (repeatable for the same
# binaries and inputs, whatever else the machine is doing; wall-clock timings on a shared
# virtual machine vary by a factor of up to 2 from run to run).
# Usage: benchmarks/bond_law_instructions.sh [side] [steps]   (default 30 x 30 sheet, 60 steps)
# CACHE=1 adds valgrind's cache simulation (32 KiB 8-way first-level data cache, 1 MiB
# 16-way last level, 64-byte lines) and prints the first-level data-cache read and write
# misses per call besides the instructions. BRANCH=1 adds valgrind's branch simulation and
# prints the conditional and indirect branches per call and how many of them its simple
# predictor (2-bit counters, last target) mispredicts: a branch on data that changes at random
# from one step to the next costs a real processor some 15-20 cycles each time it guesses wrong.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/build/yade.env"
command -v valgrind >/dev/null || { echo "valgrind is needed (apt-get install valgrind)" >&2; exit 1; }
side=${1:-30}; steps=${2:-60}
libdir=$(ls -d "$YADE_PREFIX"/lib/*/yade-*)
out=$(mktemp -d)
sim=()
[ "${CACHE:-0}" = 1 ] && sim=(--cache-sim=yes --D1=32768,8,64 --LL=1048576,16,64)
[ "${BRANCH:-0}" = 1 ] && sim+=(--branch-sim=yes)
cat > "$out/run.py" <<PY
import sys
sys.argv = ['bond_law_cost.py', '$side', '$steps', '1', 'ParallelBond,CohesionMoment']
exec(open('$here/benchmarks/bond_law_cost.py').read())
PY
env PATH=/usr/bin:/bin PYTHONPATH="$here/py:$libdir/py" OMP_NUM_THREADS=1 \
  valgrind --tool=callgrind "${sim[@]}" --callgrind-out-file="$out/cg.out" \
  "--toggle-collect=yade::Law2_ScGeom6D_ParallelBondPhys_ParallelBond::go(*" \
  "--toggle-collect=yade::Law2_ScGeom6D_CohFrictPhys_CohesionMoment::go(*" \
  /usr/bin/python3 -c "import yade; exec(open('$out/run.py').read())" > "$out/log" 2>&1
calls=$(grep -m1 "ParallelBond " "$out/log" | sed -E 's/.* ([0-9]+) bonds.*/\1/')
calls=$(( calls * (steps + 20) ))   # bond_law_cost.py runs 20 warm-up steps before timing
show=Ir
[ "${CACHE:-0}" = 1 ] && show+=,D1mr,D1mw
[ "${BRANCH:-0}" = 1 ] && show+=,Bc,Bcm,Bi,Bim
callgrind_annotate --inclusive=yes --show=$show "$out/cg.out" | grep -v thunk > "$out/annotated"
# count LAW N: the N-th event column of LAW's line, in the order of $show (Ir, then D1mr D1mw, then Bc Bcm Bi Bim)
count() { grep -m1 "$1::go" "$out/annotated" | awk -v c="$2" '{gsub(",", ""); gsub(/\([^)]*\)/, ""); $0 = $0; print $c}'; }
pb=$(count Law2_ScGeom6D_ParallelBondPhys_ParallelBond 1)
coh=$(count Law2_ScGeom6D_CohFrictPhys_CohesionMoment 1)
echo "instructions per bonded interaction per step (${side}x${side} sheet, $calls calls each):"
echo "  Law2_ScGeom6D_ParallelBondPhys_ParallelBond::go   $(( pb / calls ))"
echo "  Law2_ScGeom6D_CohFrictPhys_CohesionMoment::go     $(( coh / calls ))"
awk -v a="$pb" -v b="$coh" 'BEGIN { printf "  ratio ParallelBond / CohesionMoment: %.3f\n", a / b }'
col=2
if [ "${CACHE:-0}" = 1 ]; then
  echo "first-level data-cache misses per call (read + write):"
  for law in Law2_ScGeom6D_ParallelBondPhys_ParallelBond Law2_ScGeom6D_CohFrictPhys_CohesionMoment; do
    awk -v r="$(count $law 2)" -v w="$(count $law 3)" -v n="$calls" -v l="$law" \
      'BEGIN { printf "  %-45s %.2f + %.2f\n", l "::go", r / n, w / n }'
  done
  col=4
fi
if [ "${BRANCH:-0}" = 1 ]; then
  echo "branches per call: conditional (mispredicted), indirect (mispredicted):"
  for law in Law2_ScGeom6D_ParallelBondPhys_ParallelBond Law2_ScGeom6D_CohFrictPhys_CohesionMoment; do
    awk -v c="$(count $law $col)" -v cm="$(count $law $((col + 1)))" -v i="$(count $law $((col + 2)))" \
      -v im="$(count $law $((col + 3)))" -v n="$calls" -v l="$law" \
      'BEGIN { printf "  %-45s %.2f (%.3f), %.2f (%.3f)\n", l "::go", c / n, cm / n, i / n, im / n }'
  done
fi
rm -rf "$out"
