#!/usr/bin/env bash
# The quasi-static protocol's shear tests (benchmarks/quasi_static_check.py compares them): quick
# preset, unreinforced, 6.7 kPa, on prepared samples of seeds 1-3 shared through a sample
# store. The candidate stack and one reference per lever, each differing from it in that
# lever only:
#   cand         stiffness number 1e4, small-grain mass scaling M, contact dashpots D, I = I0
#   kappa4       the same at stiffness number 4e4            (the stiffness lever)
#   nomass       the same without the mass scaling           (the mass-scaling lever)
#   nodashpot    the same without contact dashpots           (the dashpot lever)
#   slow         the same at I = I0 / 4                      (the rate lever)
# from the environment: I0 = INERTIAL_NUMBER (default 1e-3), M = MASS_SCALING (on or off,
# default on), D = DASHPOTS, the shear command's dashpot flags (default "--restitution 0.5").
# Every test checkpoints every 2 mm and resumes: the same command goes on where the last one
# stopped (finished tests are skipped, and so are tests another invocation is running). Run
# from a checkout that no work on the code changes meanwhile (a git worktree), two tests at a
# time, one thread each.
# Usage: benchmarks/lever_runs.sh RUNS_DIR [SEEDS] [KINDS]   (default seeds "1 2 3",
#        kinds "cand nodashpot kappa4 nomass slow", run in that order, each over the seeds)
set -euo pipefail
I0=${INERTIAL_NUMBER:-1e-3}
mass=${MASS_SCALING:-on}
dashpots=${DASHPOTS:---restitution 0.5}
case "$mass" in on|off) ;; *) echo "lever_runs.sh: MASS_SCALING '$mass' is invalid: expected on or off" >&2; exit 2;; esac
slow_I=$(awk -v i="$I0" 'BEGIN { if (i + 0 <= 0) exit 1; printf "%.6g", i / 4 }') \
  || { echo "lever_runs.sh: INERTIAL_NUMBER '$I0' is not a positive number" >&2; exit 2; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=${1:?usage: benchmarks/lever_runs.sh RUNS_DIR [SEEDS] [KINDS]}
seeds=${2:-1 2 3}
kinds=${3:-cand nodashpot kappa4 nomass slow}
mkdir -p "$runs/logs"
common=(--grid none --preset quick --normal-stress 6700 --checkpoint-mm 2 --servo-integral-steps 25
        --samples "$runs/samples")
args() {
  case "$1" in
    cand)      echo "--stiffness-number 1e4 --mass-scaling $mass $dashpots --inertial-number $I0";;
    kappa4)    echo "--stiffness-number 4e4 --mass-scaling $mass $dashpots --inertial-number $I0";;
    nomass)    echo "--stiffness-number 1e4 --mass-scaling off $dashpots --inertial-number $I0";;
    nodashpot) echo "--stiffness-number 1e4 --mass-scaling $mass --contact-damping 0 --inertial-number $I0";;
    slow)      echo "--stiffness-number 1e4 --mass-scaling $mass $dashpots --inertial-number $slow_I";;
    *) echo "lever_runs.sh: kind '$1' is unknown: expected cand, kappa4, nomass, nodashpot or slow" >&2; exit 2;;
  esac
}
run_one() {
  local k=${1%%:*} s=${1##*:}
  local out="$runs/${k}_s$s"
  [ -f "$out/summary.json" ] && return 0
  # a test that another invocation is running (its process, or its lock) is left to it
  pgrep -f -- "--out $out\$" >/dev/null && return 0
  # a test of a seed whose sample is still being prepared (by the first test of that seed)
  # waits for it, at most two hours (then it prepares the sample itself)
  local waited=0
  while [ "$k" != "$first" ] && [ ! -f "$runs/samples/quick_none_s$s/prepared.json" ] && [ $waited -lt 7200 ]; do
    sleep 30; waited=$((waited + 30))
  done
  # shellcheck disable=SC2046
  flock -n "$runs/logs/${k}_s$s.lock" env GEOGRID_THREADS=1 "$here/scripts/geogrid" shear "${common[@]}" --seed "$s" \
    $(args "$k") --out "$out" >> "$runs/logs/${k}_s$s.log" 2>&1 \
    || echo "lever_runs.sh: $k seed $s stopped or running elsewhere (see $runs/logs/${k}_s$s.log)" >&2
}
busy() {   # tests going: this invocation's, or any test writing under RUNS_DIR
  local mine theirs
  mine=$(jobs -rp | wc -l)
  theirs=$(pgrep -fc -- "runs/main.py shear .*--out $runs/" || true)
  echo $(( mine > theirs ? mine : theirs ))
}
two_at_a_time() {
  for j in "$@"; do
    while [ "$(busy)" -ge 2 ]; do sleep 15; done
    run_one "$j" &
    sleep 2
  done
  wait
}
# lever by lever, each over every seed (the first kind prepares each seed's sample into the
# store; the others of that seed wait for it), two tests at a time
first=${kinds%% *}
queue=()
for k in $kinds; do
  for s in $seeds; do
    queue+=("$k:$s")
  done
done
two_at_a_time "${queue[@]}"
