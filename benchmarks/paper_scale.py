"""What the paper-scale shear test costs on this machine, and what would bring 30 mm of
shear under a wall-time budget.

Run:  scripts/yade -j1 -n -x benchmarks/paper_scale.py [OUT] [spheres-per-clump,...] [budget_h]
      (default OUT benchmarks/results/paper_scale; spheres per clump "all,12,6": the paper's
      25-50 of every template, and the first 12 and 6 of each; budget 24 h)

For each sphere count it runs estimate.paper_cost on the paper preset (the full box counted,
a sub-volume built and timed at 1 thread; see yade_geogrid.runs.estimate): spheres, memory, cost
per step, time step and steps for 30 mm at the preset's inertial number, hence the hours
of one test at 1 thread. OUT/paper_scale.json is written after every measurement and a run
started again with the same OUT goes on where it stopped.

Then, for each, the levers that are arithmetic on those measurements, each stated with what
it assumes:
- threads: hours / (n * efficiency), with the 2-thread efficiency measured by the throughput
  harness on the quick shear test (benchmarks/results/throughput/throughput.json; 2 cores
  here, so more threads are an extrapolation at that efficiency), and the threads it would
  take to meet the budget;
- the inertial number 4 x the preset's (4 x fewer steps; whether that rate is quasi-static is
  the quasi-static check's question, undecided so far);
- besides it, the contact stiffness x 0.1 as the quick preset has it (stiffness_factor; the
  time step sqrt(10) x longer, dt ~ sqrt(m/k), the relation estimate.paper_cost itself uses).
YADE's MPI build is not built here, so nothing is measured for it.
"""
import dataclasses
import json
import math
import os
import sys
from statistics import median

from yade_geogrid.analysis import machine
from yade_geogrid.procedures import subballast
from yade_geogrid.runs import estimate

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results", "paper_scale")
counts = sys.argv[2].split(",") if len(sys.argv) > 2 else ["all", "12", "6"]
budget_h = float(sys.argv[3]) if len(sys.argv) > 3 else 24.0
for c in counts:
    if c != "all" and not (c.isdigit() and int(c) >= 1):
        sys.exit(f"paper_scale.py: spheres per clump {c!r}: expected 'all' or an integer >= 1")
if not budget_h > 0:
    sys.exit(f"paper_scale.py: budget {budget_h} h: expected > 0 hours")
thr_path = os.path.join(here, "results", "throughput", "throughput.json")
if not os.path.exists(thr_path):
    sys.exit(f"paper_scale.py: {thr_path} not found: expected the throughput harness's results "
             "(benchmarks/throughput.py), whose 2-thread speed-up this script uses")


def two_thread_efficiency():
    """Speed-up at 2 threads over 1 of this package's quick shear test, per thread: the medians
    of the throughput harness's rounds."""
    cases = json.load(open(thr_path))["cases"]
    per = lambda t: [r["seconds_per_step"] for r in cases
                     if r["case"] == "shear-quick" and r["args"].get("stack") == "package" and r["threads"] == t]
    one, two = per(1), per(2)
    if not one or not two:
        sys.exit(f"paper_scale.py: {thr_path} holds no 1- and 2-thread runs of the package's shear test")
    return median(one) / median(two) / 2


os.makedirs(out, exist_ok=True)
path = os.path.join(out, "paper_scale.json")
done = json.load(open(path)) if os.path.exists(path) else {}
paper = subballast.preset("paper")
for c in counts:
    if c in done:
        continue
    p = paper if c == "all" else dataclasses.replace(paper, spheres_per_clump=int(c))
    print(f"paper preset, spheres per clump {c}: measuring a sub-volume", flush=True)
    done[c] = estimate.paper_cost(p)
    with open(path, "w") as fh:
        json.dump(done, fh, indent=1)

eff = two_thread_efficiency()
soft = math.sqrt(10)
lines = ["# Paper-scale shear test: cost and levers", "", f"Machine: {machine.describe()}.", "",
         f"`scripts/yade -j1 -n -x benchmarks/paper_scale.py {out} {','.join(counts)} {budget_h:g}`. Each row is "
         "estimate.paper_cost on the paper preset (the full box counted, a sub-volume built and timed at 1 thread, "
         "extrapolated linearly in the number of spheres); wall-clock figures of a shared machine. Hours are those of "
         "30 mm of shear.", "",
         "| spheres per clump | clumps | spheres | memory [GB] | s/step (1 thread) | time step [s] | steps for 30 mm | "
         "hours, 1 thread | with I x 4 | with I x 4, stiffness x 0.1 | threads for <= %g h | the same with both levers |"
         % budget_h,
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
for c in counts:
    r = done[c]
    h = r["estimated_hours_for_30mm"]
    both = h / 4 / soft
    lines.append(f"| {c} | {r['n_clumps']:,} | {r['n_spheres']:,} | {r['estimated_memory_GB']:.1f} | "
                 f"{r['estimated_seconds_per_step']:.2f} | {r['timestep_s']:.3g} | {r['steps_for_30mm']:.3g} | "
                 f"{h:,.0f} | {h / 4:,.0f} | {both:,.0f} | {math.ceil(h / (budget_h * eff)):,} | "
                 f"{math.ceil(both / (budget_h * eff)):,} |")
lines += ["", f"Threads: at {eff:.2f} of a thread each (speed-up {2 * eff:.2f} at 2 threads over 1, the package's quick "
          "shear test in the throughput harness); more threads than this machine's 2 are an extrapolation at that "
          "efficiency, an upper bound on what they give. I x 4 assumes the faster rate quasi-static, which the "
          "quasi-static check has not decided; stiffness x 0.1 is the quick preset's (time step x sqrt(10))."]
with open(os.path.join(out, "paper_scale.md"), "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("\n".join(lines))
