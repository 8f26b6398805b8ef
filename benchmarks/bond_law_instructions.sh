#!/usr/bin/env bash
# Deterministic companion of bond_law_cost.py: machine instructions per bonded interaction
# per step of each law's go(), counted by valgrind's callgrind (repeatable for the same
# binaries and inputs, whatever else the machine is doing; wall-clock timings on a shared
# virtual machine vary by a factor of up to 2 from run to run).
# Usage: benchmarks/bond_law_instructions.sh [side] [steps]   (default 30 x 30 sheet, 60 steps)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/build/yade.env"
command -v valgrind >/dev/null || { echo "valgrind is needed (apt-get install valgrind)" >&2; exit 1; }
side=${1:-30}; steps=${2:-60}
libdir=$(ls -d "$YADE_PREFIX"/lib/*/yade-*)
out=$(mktemp -d)
cat > "$out/run.py" <<PY
import sys
sys.argv = ['bond_law_cost.py', '$side', '$steps', '1']
exec(open('$here/benchmarks/bond_law_cost.py').read())
PY
env PATH=/usr/bin:/bin PYTHONPATH="$here/py:$libdir/py" OMP_NUM_THREADS=1 \
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.out" \
  "--toggle-collect=yade::Law2_ScGeom6D_ParallelBondPhys_ParallelBond::go(*" \
  "--toggle-collect=yade::Law2_ScGeom6D_CohFrictPhys_CohesionMoment::go(*" \
  /usr/bin/python3 -c "import yade; exec(open('$out/run.py').read())" > "$out/log" 2>&1
calls=$(grep -m1 "ParallelBond " "$out/log" | sed -E 's/.* ([0-9]+) bonds.*/\1/')
calls=$(( calls * (steps + 20) ))   # bond_law_cost.py runs 20 warm-up steps before timing
callgrind_annotate --inclusive=yes "$out/cg.out" | grep -v thunk > "$out/annotated"
count() { grep -m1 "$1::go" "$out/annotated" | awk '{gsub(",","",$1); print $1}'; }
pb=$(count Law2_ScGeom6D_ParallelBondPhys_ParallelBond)
coh=$(count Law2_ScGeom6D_CohFrictPhys_CohesionMoment)
echo "instructions per bonded interaction per step (${side}x${side} sheet, $calls calls each):"
echo "  Law2_ScGeom6D_ParallelBondPhys_ParallelBond::go   $(( pb / calls ))"
echo "  Law2_ScGeom6D_CohFrictPhys_CohesionMoment::go     $(( coh / calls ))"
awk -v a="$pb" -v b="$coh" 'BEGIN { printf "  ratio ParallelBond / CohesionMoment: %.3f\n", a / b }'
rm -rf "$out"
