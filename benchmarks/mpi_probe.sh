#!/usr/bin/env bash
# Every case of mpi_probe.py serially and on 3 ranks (2 subdomains; oversubscribed on 2 cores
# is fine), with the YADE of `scripts/bootstrap --mpi`; prints each run's RESULT / ROW lines or
# its error. Usage: benchmarks/mpi_probe.sh [STEPS]   (default 2000)
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
steps=${1:-2000}
export GEOGRID_BUILD=build-mpi OMP_NUM_THREADS=1
. "$here/scripts/yade-env.sh"
command -v mpiexec >/dev/null || { echo "mpi_probe: mpiexec not found (Debian: openmpi-bin)" >&2; exit 1; }
log=$(mktemp)
run() {  # label, command...
  local label=$1; shift
  timeout 600 "$@" >"$log" 2>&1
  local rc=$?
  echo "== $label (exit $rc)"
  grep -E "^(RESULT|ROW)" "$log" | sort -u
  grep -qE "^RESULT" "$log" || grep -E "Error|error|Segmentation fault|Signal:" "$log" | grep -v "^\[vm" | head -3
  grep -E "Signal: |yade::[A-Za-z]+::[A-Za-z]+" "$log" | head -2 | sed 's/.*\(yade::[A-Za-z:]*\).*/  in \1/;s/.*Signal: /  signal: /' | sort -u
}
mpi=(mpiexec --allow-run-as-root --oversubscribe -n 3 "$yade_exe" -n -x "$here/benchmarks/mpi_probe.py")
for c in spheres clumps split_clumps bonds servo; do
  run "$c serial" "$yade_exe" -n -x "$here/benchmarks/mpi_probe.py" "$c" "$steps" 2
  run "$c 3 ranks" "${mpi[@]}" "$c" "$steps"
done
run "clumps 3 ranks, merged at the end" env PROBE_MERGE=1 "${mpi[@]}" clumps "$steps"
run "spheres 3 ranks, the package's collider" env PROBE_OWN_COLLIDER=1 "${mpi[@]}" spheres "$steps"
rm -f "$log"
