"""Where a step of the shear test goes, and what the package's collider saves: on prepared
quick samples (unreinforced, with a grid), each consolidated once, the shear test's engines
timed per engine (O.timingEnabled), NewtonIntegrator's parts, the functions sampled by
`perf record` (the functors of the interaction loop among them), and the interactions by kind,
for three stacks side by side, at 1 and 2 threads:

  yade         YADE's built-in linear stack (InsertionSortCollider, Ig2_*_ScGeom, FrictPhys,
               Cundall-Strack) on the same grains (samples without a grid only: it has no bonds)
  package-isc  this package's stack with YADE's InsertionSortCollider (the stack before
               VerletInsertionSortCollider)
  package      this package's stack as bonds.engines() builds it (VerletInsertionSortCollider)

Run:  scripts/yade -n -x benchmarks/step_profile.py --sample DIR [--sample DIR ...] [--steps N]
          [--blocks B] [--rounds R] [--threads 1,2] [--no-perf] [--out DIR]
  --sample  a shear run's directory holding prepared.yade.gz and state.json (e.g. from
            `scripts/geogrid shear --grid none --preset quick --seed 4 --distance 0.001 --out DIR`)
  --steps   timed steps per block (default 200); --blocks per run, the fastest counts (3);
            --rounds: runs of each stack, in the order a b c c b a ... (default 2)
  --out     step_profile.md and step_profile.json (written after every case; run again with
            the same --out, an interrupted run goes on where it stopped); default
            benchmarks/results/step_profile

Each case runs in its own YADE process (benchmarks/throughput_case.py, case shear-quick).
Wall-clock figures on a shared 2-core machine: compare within one invocation only.
"""
import argparse
import json
import os
import sys
from statistics import median

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
sys.path.insert(0, here)
from throughput import machine, run_case  # noqa: E402
from yade_geogrid.analysis.run_folder import RunFolder  # noqa: E402

STACKS = {"yade": dict(stack="yade"), "package-isc": dict(stack="package", collider="yade"),
          "package": dict(stack="package")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", action="append", required=True)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--blocks", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--no-perf", action="store_true", help="skip the perf profile")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(here), "benchmarks", "results", "step_profile"))
    a = ap.parse_args()
    for k in ("steps", "blocks", "rounds"):
        if getattr(a, k) < 1:
            sys.exit(f"--{k} {getattr(a, k)} is invalid: expected an integer >= 1")
    for d in a.sample:
        for f in ("prepared.yade.gz", "state.json"):
            if not os.path.exists(os.path.join(d, f)):
                sys.exit(f"--sample {d}: {f} not found: expected a shear run's output directory")
    threads = [int(t) for t in a.threads.split(",")]
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "step_profile.json")
    done = json.load(open(path)) if os.path.exists(path) else []
    results = []
    for d in a.sample:
        name = os.path.basename(os.path.normpath(d))
        state = RunFolder(d).read_state()
        stacks = [s for s in STACKS if not (s == "yade" and state.grid_ids)]
        scene = os.path.join(a.out, f"consolidated_{name}.yade.gz")
        for t in threads:
            for k in range(a.rounds):
                for stack in (stacks if k % 2 == 0 else stacks[::-1]):
                    key = [name, stack, t, k, a.steps, a.blocks]
                    old = [r for r in done if r["key"] == key]
                    if old:
                        results.append(old[0])
                        continue
                    if not os.path.exists(scene + ".json"):
                        print(f"consolidating {d} to 6.7 kPa -> {scene}", flush=True)
                        run_case("consolidate", dict(sample=d, out=scene), max(threads))
                    r = run_case("shear-quick", dict(scene=scene, sample=d, steps=a.steps, blocks=a.blocks, warmup=100,
                                                     density_kg_m3=state.density_kg_m3, perf=not a.no_perf,
                                                     **STACKS[stack]), t)
                    r.update(key=key, sample=name, stack_name=stack, round=k)
                    results.append(r)
                    with open(path, "w") as fh:
                        json.dump(results, fh, indent=1)
        for f in (scene, scene + ".json"):
            if os.path.exists(f):
                os.remove(f)
    with open(path, "w") as fh:
        json.dump(results, fh, indent=1)
    write_report(results, a, os.path.join(a.out, "step_profile.md"))
    print(open(os.path.join(a.out, "step_profile.md")).read())


def write_report(results, a, path):
    cmd = ("scripts/yade -n -x benchmarks/step_profile.py " + " ".join(f"--sample {s}" for s in a.sample)
           + f" --steps {a.steps} --blocks {a.blocks} --rounds {a.rounds} --threads {a.threads}")
    out = ["# Where a step goes", "", f"`{cmd}` on {machine.describe()}. Each figure: the fastest of "
           f"{a.blocks} blocks of {a.steps} steps in one run; per stack the median over the rounds (run in the order "
           "a b c c b a ...). Engine and Newton times are O.timingEnabled's, per step, summed over the run's blocks.", ""]
    samples = list(dict.fromkeys(r["sample"] for r in results))
    for s in samples:
        rows = [r for r in results if r["sample"] == s]
        r0 = rows[0]
        out += [f"## {s}: {r0['n_spheres']:,} spheres, {r0['n_bodies']:,} bodies, dt {r0['dt_s']:.3g} s", "",
                "| stack | threads | collider | s/step (rounds) | median s/step | memory [B/sphere] | interactions: total, "
                "potential, bonds, grain-grain, grain-grid, grid-grid, with walls |", "|---|---|---|---|---|---|---|"]
        med = {}
        for t in sorted({r["threads"] for r in rows}):
            for st in STACKS:
                rr = [r for r in rows if r["threads"] == t and r["stack_name"] == st]
                if not rr:
                    continue
                m = median(r["seconds_per_step"] for r in rr)
                med[(st, t)] = m
                n = rr[-1]["interactions"]
                out.append(f"| {st} | {t} | {rr[-1]['collider']} | {', '.join('%.4f' % r['seconds_per_step'] for r in rr)} | "
                           f"{m:.4f} | {median(r['bytes_per_sphere'] for r in rr):,.0f} | {n['total']:,}, {n['potential']:,}, "
                           f"{n['bond']:,}, {n['grain_grain']:,}, {n['grain_grid']:,}, {n['grid_grid']:,}, {n['wall']:,} |")
        out += ["", "| ratio | threads | value |", "|---|---|---|"]
        for t in sorted({k[1] for k in med}):
            if ("package", t) in med and ("yade", t) in med:
                out.append(f"| package / yade (built-in stack) | {t} | {med[('package', t)] / med[('yade', t)]:.3f} |")
            if ("package", t) in med and ("package-isc", t) in med:
                out.append(f"| package / package-isc (the stack before) | {t} | "
                           f"{med[('package', t)] / med[('package-isc', t)]:.3f} |")
        for t in sorted({r["threads"] for r in rows}):
            out += ["", f"### engines per step [ms], {t} thread(s), last round", "",
                    "| engine | " + " | ".join(st for st in STACKS if any(r["stack_name"] == st for r in rows)) + " |",
                    "|---|" + "---|" * len([st for st in STACKS if any(r["stack_name"] == st for r in rows)])]
            last = {st: [r for r in rows if r["threads"] == t and r["stack_name"] == st][-1]
                    for st in STACKS if any(r["stack_name"] == st and r["threads"] == t for r in rows)}
            names = list(dict.fromkeys(k for r in last.values() for k in r["engine_ns_per_step"]))
            for e in names + ["Newton: " + k for k in next(iter(last.values()))["newton_parts_ns_per_step"]]:
                vals = []
                for st, r in last.items():
                    if e.startswith("Newton: "):
                        v = r["newton_parts_ns_per_step"].get(e[8:])
                    else:
                        v = r["engine_ns_per_step"].get(e)
                    vals.append("" if v is None else f"{v / 1e6:.3f}")
                out.append(f"| {e} | " + " | ".join(vals) + " |")
            for st, r in last.items():
                if r.get("perf_functions"):
                    out += ["", f"perf, {st}, {t} thread(s): " + "; ".join(f"{p:.1f} % {fn}" for p, fn in r["perf_functions"][:14])]
        out.append("")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
