"""Throughput on this machine, in one invocation: YADE's own clump example and a DEM2020
benchmark case from the YADE source tree, and this package's shear test on one unreinforced
quick sample with (a) YADE's built-in law stack and (b) this package's, each at 1 and 2
OpenMP threads; then the cost per step against the number of spheres (regular packings of
three sphere sizes in the same box, both stacks) on a log-log plot.

Run:  scripts/yade -n -x benchmarks/throughput.py --sample DIR [--steps N] [--blocks B] [--rounds R]
                                                   [--threads 1,2] [--radii-mm 8,5.5,4] [--out DIR]
  --sample  a shear run's output directory holding its prepared.yade.gz and state.json, e.g.
            of `scripts/geogrid shear --grid none --preset quick --seed 1 --distance 0.05
            --out DIR` (the preparation takes about 5 min on 2 threads here)
  --out     where throughput.md, throughput.json (written after every case) and scaling.png
            are written (default benchmarks/results/throughput); run again with the same
            --out, an interrupted run goes on where it stopped (and a finished one only
            writes its report again)

Each case runs in its own YADE process (benchmarks/throughput_case.py), so that the resident
memory it adds is its own. Figures are wall-clock: on a shared machine they vary from run to
run (each case is timed in blocks, of which the fastest counts), and the two stacks of the
shear test are compared in rounds run back to back.

The cases:
- yade-clump-triax: examples/clumps/triax-basic-with-clumps.py (512 clumps, FrictMat,
  CundallStrack, TriaxialCompressionEngine, damping 0.4), unchanged but for its GUI calls.
- yade-dem2020-drum: examples/DEM2020Benchmark/Case2_rotating_drum_openmp.py (Hertz-Mindlin,
  facets, gravity) up to its run loop; its particle and drum files, which the script
  downloads, are generated here (see throughput_case.drum_inputs).
- shear-quick (a) yade / (b) package: the sample consolidated to 6.7 kPa once, then from that
  state with all interactions rebuilt, the campaign's shear engines (servo, fabric recorder,
  undamped, quasi-static velocity) with either YADE's linear law stack (same density,
  friction and, through Ip2's kn/ks MatchMakers, the same stiffness on every contact as the
  linear model's, so the same time step) or this package's.
- hexa (a) / (b): the quick box filled with a regular hexagonal packing of spheres of 8, 5.5
  and 4 mm, sheared in the same way: the scaling series.
"""
import argparse
import json
import os
import subprocess
from statistics import median
import sys

from yade_geogrid.analysis import machine
from yade_geogrid.analysis.run_folder import RunFolder

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
root = os.path.dirname(here)


# timed steps per block of each case for --steps 300 (about 5 s per block here at 1 thread);
# hexa's is that of 4 mm spheres, larger spheres get more steps (as many fewer spheres)
STEPS = {"yade-clump-triax": 1500, "yade-dem2020-drum": 300, "shear-quick": 300, "hexa": 60}


def yade_env():
    path = os.path.join(root, "build", "yade.env")
    if not os.path.exists(path):
        sys.exit(f"{path} not found: run scripts/bootstrap first")
    env = {}
    with open(path) as fh:
        for line in fh:
            k, _, v = line.strip().partition("=")
            env[k] = v
    return env


def run_case(case, args, threads):
    cmd = [os.path.join(root, "scripts", "yade"), f"-j{threads}", "-n", "-x", os.path.join(here, "throughput_case.py"),
           case, json.dumps(args)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    lines = [line for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if p.returncode != 0 or not lines:
        sys.stderr.write(p.stdout[-3000:] + p.stderr[-3000:])
        raise RuntimeError(f"case {case} {args} at {threads} thread(s) failed (exit {p.returncode})")
    r = json.loads(lines[-1][len("RESULT "):])
    if "sphere_steps_per_s" in r:
        print(f"  {case:18s} {args.get('stack', ''):8s} {threads} thr: {r['n_spheres']} spheres, "
              f"{r['sphere_steps_per_s']:,.0f} sphere-steps/s", flush=True)
    return r


def check_args(a, counts):
    """Exit with a message naming the value unless --sample is a shear run's directory and
    every option in `counts` is an integer >= 1."""
    for f in ("prepared.yade.gz", "state.json"):
        if not os.path.exists(os.path.join(a.sample, f)):
            sys.exit(f"--sample {a.sample}: {f} not found: expected a shear run's output directory")
    for k in counts:
        if getattr(a, k) < 1:
            sys.exit(f"--{k} {getattr(a, k)} is invalid: expected an integer >= 1")


def shares_text(r, top=4):
    s = sorted(r["engine_shares"].items(), key=lambda kv: -kv[1])[:top]
    return ", ".join(f"{k} {v:.0%}" for k, v in s)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", required=True, help="a shear run's directory (prepared.yade.gz, state.json)")
    ap.add_argument("--steps", type=int, default=300,
                    help="timed steps per block of the shear test (default 300; the other cases scale it, see STEPS)")
    ap.add_argument("--blocks", type=int, default=3, help="timed blocks per run; the fastest counts (default 3)")
    ap.add_argument("--rounds", type=int, default=2,
                    help="runs of each shear-test stack, in the order a b b a ... (default 2)")
    ap.add_argument("--threads", default="1,2", help="OpenMP thread counts (default 1,2)")
    ap.add_argument("--radii-mm", default="8,5.5,4", help="sphere radii of the scaling series [mm] (default 8,5.5,4)")
    ap.add_argument("--out", default=os.path.join(here, "results", "throughput"))
    a = ap.parse_args()
    check_args(a, ("steps", "blocks", "rounds"))
    threads = [int(t) for t in a.threads.split(",")]
    radii = [float(r) * 1e-3 for r in a.radii_mm.split(",")]
    env = yade_env()
    src = env["YADE_SOURCE_DIR"]
    os.makedirs(a.out, exist_ok=True)
    state = RunFolder(a.sample).read_state()
    # A run interrupted and started again with the same --out goes on: cases already in its
    # throughput.json (same case, stack, round, size, threads, steps and blocks) are kept.
    path = os.path.join(a.out, "throughput.json")
    done = json.load(open(path)) if os.path.exists(path) else dict(cases=[], scaling=[])
    results, scaling = [], []
    key = lambda case, args, t: (case, args.get("stack"), args.get("round"), args.get("radius_m"), args["steps"],
                                 args["blocks"], t)
    scene = os.path.join(a.out, "consolidated.yade.gz")   # removed once every case has run

    def save():
        with open(path, "w") as fh:
            json.dump(dict(cases=results, scaling=scaling), fh, indent=1)

    def run(rows, case, args, t):
        old = [r for r in done["cases"] + done["scaling"] if key(r["case"], r["args"], r["threads"]) == key(case, args, t)]
        if old:
            rows.append(old[0])
            return
        if case == "shear-quick" and not os.path.exists(scene + ".json"):
            print(f"consolidating {a.sample} to 6.7 kPa -> {scene}", flush=True)
            run_case("consolidate", dict(sample=a.sample, out=scene), max(threads))
        rows.append(run_case(case, args, t))
        save()

    n = lambda case: max(1, int(STEPS[case] * a.steps / STEPS["shear-quick"]))
    common = dict(blocks=a.blocks)
    for t in threads:
        for case in ("yade-clump-triax", "yade-dem2020-drum"):
            run(results, case, dict(yade_source=src, steps=n(case), **common), t)
        order = ["yade", "package"]
        for k in range(a.rounds):
            for stack in (order if k % 2 == 0 else order[::-1]):
                run(results, "shear-quick", dict(scene=scene, sample=a.sample, stack=stack, steps=a.steps,
                                                 density_kg_m3=state.density_kg_m3, round=k, **common), t)
    for r in radii:
        for stack in ("yade", "package"):
            run(scaling, "hexa", dict(radius_m=r, stack=stack, steps=max(20, int(n("hexa") * (r / 4e-3) ** 3)), **common), 1)
    save()   # also after a resumed run that had nothing left to do
    for f in (scene, scene + ".json"):
        if os.path.exists(f):
            os.remove(f)
    write_report(results, scaling, a, os.path.join(a.out, "throughput.md"))
    plot_scaling(scaling, os.path.join(a.out, "scaling.png"))
    print(open(os.path.join(a.out, "throughput.md")).read())


def write_report(results, scaling, a, path):
    out = ["# Throughput", "", f"`scripts/yade -n -x benchmarks/throughput.py --sample {a.sample} --steps {a.steps} "
           f"--blocks {a.blocks} --rounds {a.rounds} --threads {a.threads} --radii-mm {a.radii_mm}` on {machine.describe()}. "
           "Wall-clock figures: each the fastest block of one run (the same block of steps takes up to twice as long "
           "from one minute to the next on this shared virtual machine); the shear test's stacks were run in the "
           "order a b b a ..., and their ratio is the median of the rounds' ratios.", "",
           "| case | stack | threads | spheres | contacts | dt [s] | s/step | sphere-steps/s | memory [B/sphere] | largest engine shares |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        stack = r["args"].get("stack", "YADE example") + (f" (round {r['args']['round']})" if "round" in r["args"] else "")
        out.append(f"| {r['case']} | {stack} | {r['threads']} | {r['n_spheres']:,} | "
                   f"{r['n_contacts']:,} | {r['dt_s']:.3g} | {r['seconds_per_step']:.4f} | "
                   f"{r['sphere_steps_per_s']:,.0f} | {r['bytes_per_sphere']:,.0f} | {shares_text(r)} |")
    threads = sorted({r["threads"] for r in results})
    per = lambda case, stack, t: [r["seconds_per_step"] for r in results
                                  if r["case"] == case and r["args"].get("stack") == stack and r["threads"] == t]
    out += ["", "## Package stack (b) against YADE's (a) on the same sample", "",
            "| threads | (a) s/step, rounds | (b) s/step, rounds | (b)/(a) per round | median (target <= 0.6) |",
            "|---|---|---|---|---|"]
    for t in threads:
        ya, pk = per("shear-quick", "yade", t), per("shear-quick", "package", t)
        ratios = [p / y for p, y in zip(pk, ya)]
        out.append(f"| {t} | {', '.join(f'{x:.4f}' for x in ya)} | {', '.join(f'{x:.4f}' for x in pk)} | "
                   f"{', '.join(f'{x:.3f}' for x in ratios)} | {median(ratios):.3f} |")
    if 1 in threads and len(threads) > 1:
        t2 = max(threads)
        out += ["", f"## OpenMP: speed-up at {t2} threads over 1 (target on the quick shear test >= 1.7)", "",
                f"| case | stack | speed-up (s/step at 1 thread / at {t2}, medians of the runs) |", "|---|---|---|"]
        for case, stack in (("yade-clump-triax", None), ("yade-dem2020-drum", None), ("shear-quick", "yade"),
                            ("shear-quick", "package")):
            one, two = per(case, stack, 1), per(case, stack, t2)
            if one and two:
                out.append(f"| {case} | {stack or 'YADE example'} | {median(one) / median(two):.2f} |")
    out += ["", "## Cost per step against the number of spheres (1 thread)", "",
            "| radius [mm] | stack | spheres | contacts | s/step | s per sphere-step |", "|---|---|---|---|---|---|"]
    for r in scaling:
        out.append(f"| {r['args']['radius_m'] * 1e3:g} | {r['args']['stack']} | {r['n_spheres']:,} | {r['n_contacts']:,} | "
                   f"{r['seconds_per_step']:.4f} | {r['seconds_per_step'] / r['n_spheres']:.3g} |")
    for stack in ("yade", "package"):
        s = [r for r in scaling if r["args"]["stack"] == stack]
        if len(s) >= 2:
            out.append(f"\nlog-log slope of s/step against spheres, {stack}: {slope(s):.3f}")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def slope(rows):
    import numpy as np
    x = np.log([r["n_spheres"] for r in rows])
    y = np.log([r["seconds_per_step"] for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def plot_scaling(scaling, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 4))
    for stack, m in (("yade", "o"), ("package", "s")):
        s = sorted((r for r in scaling if r["args"]["stack"] == stack), key=lambda r: r["n_spheres"])
        ax.loglog([r["n_spheres"] for r in s], [r["seconds_per_step"] for r in s], m + "-",
                  label=f"{'(a) YADE' if stack == 'yade' else '(b) package'} stack, slope {slope(s):.2f}")
    ax.set_xlabel("spheres")
    ax.set_ylabel("wall time per step [s] (1 thread)")
    ax.set_title("regular packings in the quick shear box")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":   # (benchmarks/omp_speedup.py imports run_case)
    main()
    sys.stdout.flush()
    os._exit(0)   # as the other benchmarks: no wait for YADE's own shutdown
