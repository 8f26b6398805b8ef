"""YADE's own examples with this package's collider in place of YADE's: the clump example
(examples/clumps/triax-basic-with-clumps.py) and DEM2020's rotating drum
(examples/DEM2020Benchmark/Case2_rotating_drum_openmp.py), each run unchanged with its
InsertionSortCollider and again with VerletInsertionSortCollider (same bound functors and
stride settings, benchmarks/throughput_case.replace_collider), at 1 and 2 threads:

- the time per step of each, in rounds run in the order a b b a ..., and their ratio
  (median of the rounds' ratios);
- whether the results are the same: both run the same steps at 1 thread from the same start,
  and their final states are compared (the set of real interactions; positions relative to
  the smallest radius; contact forces relative to the largest). The collider holds pairs back,
  so its container holds other interactions in another order, and a body's forces are summed
  in another order: the runs agree to round-off, which the granular dynamics then
  amplify step by step; the comparison is therefore made after a few steps and after many.

Run:  scripts/yade -n -x benchmarks/collider_examples.py [--rounds R] [--blocks B] [--threads 1,2]
          [--compare-steps 100,2000] [--out DIR]
  --out  collider_examples.md and .json (written after every case; run again with the same
         --out, an interrupted run goes on where it stopped); default
         benchmarks/results/collider_examples

Each case runs in its own YADE process (benchmarks/throughput_case.py). Wall-clock figures
on a shared 2-core machine: compare within one invocation only.
"""
import argparse
import json
import os
import sys
import tempfile
from statistics import median

here = os.path.dirname(os.path.abspath(sys.argv[0]))   # under `yade -x`, __file__ is yade's own
sys.path.insert(0, here)
from throughput import STEPS, machine, run_case, yade_env  # noqa: E402

CASES = ("yade-clump-triax", "yade-dem2020-drum")
COLLIDERS = ("yade", "verlet")


def compare(a_path, b_path):
    """The two final states' differences: equal step counts, whether the real interactions
    are the same pairs, the largest position difference over the smallest sphere radius, and
    the largest contact-force difference (normal and shear) over the largest normal force."""
    import numpy as np
    a, b = np.load(a_path), np.load(b_path)
    if int(a["iter"]) != int(b["iter"]) or not np.array_equal(a["ids"], b["ids"]):
        raise RuntimeError(f"{a_path} and {b_path} are not states of the same scene at the same step")
    same_pairs = a["pairs"].shape == b["pairs"].shape and bool(np.array_equal(a["pairs"], b["pairs"]))
    out = dict(step=int(a["iter"]), real_a=int(len(a["pairs"])), real_b=int(len(b["pairs"])), same_pairs=same_pairs,
               max_dpos_over_rmin=float(np.abs(a["pos"] - b["pos"]).max() / float(a["r_min"])))
    if same_pairs and len(a["pairs"]):
        scale = float(np.linalg.norm(a["fn"], axis=1).max())
        out["max_dforce_over_max_fn"] = float(max(np.abs(a["fn"] - b["fn"]).max(), np.abs(a["fs"] - b["fs"]).max()) / scale)
    else:   # pairs that one run has and the other has not
        sa, sb = set(map(tuple, a["pairs"])), set(map(tuple, b["pairs"]))
        out["pairs_only_a"], out["pairs_only_b"] = len(sa - sb), len(sb - sa)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--blocks", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--compare-steps", default="100,2000")
    ap.add_argument("--out", default=os.path.join(here, "results", "collider_examples"))
    a = ap.parse_args()
    for k in ("rounds", "blocks"):
        if getattr(a, k) < 1:
            sys.exit(f"--{k} {getattr(a, k)} is invalid: expected an integer >= 1")
    try:
        threads = [int(t) for t in a.threads.split(",")]
        compare_steps = [int(n) for n in a.compare_steps.split(",")]
    except ValueError:
        sys.exit(f"--threads {a.threads!r} / --compare-steps {a.compare_steps!r}: expected comma-separated integers")
    if min(threads) < 1 or min(compare_steps) < 1:
        sys.exit(f"--threads {a.threads} / --compare-steps {a.compare_steps}: expected integers >= 1")
    src = yade_env()["YADE_SOURCE_DIR"]
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "collider_examples.json")
    done = json.load(open(path)) if os.path.exists(path) else dict(timing=[], compare=[])
    res = dict(timing=[], compare=[])

    def save():
        with open(path, "w") as fh:
            json.dump(res, fh, indent=1)

    for case in CASES:
        for t in threads:
            for k in range(a.rounds):
                for col in (COLLIDERS if k % 2 == 0 else COLLIDERS[::-1]):
                    key = [case, col, t, k, a.blocks]
                    old = [r for r in done["timing"] if r["key"] == key]
                    if old:
                        res["timing"].append(old[0])
                        continue
                    r = run_case(case, dict(yade_source=src, steps=STEPS[case], blocks=a.blocks, collider=col), t)
                    r["key"] = key
                    res["timing"].append(r)
                    save()
        for n in compare_steps:
            key = [case, n]
            old = [r for r in done["compare"] if r["key"] == key]
            if old:
                res["compare"].append(old[0])
                continue
            d = tempfile.mkdtemp(prefix="collider_examples_")
            dumps = {}
            for col in COLLIDERS:
                dumps[col] = os.path.join(d, f"{col}.npz")
                run_case(case, dict(yade_source=src, steps=n, blocks=1, warmup=1, collider=col, dump=dumps[col]), 1)
            c = compare(dumps["yade"], dumps["verlet"])
            c["key"] = key
            print(f"  {case} after {n} steps: {c}", flush=True)
            res["compare"].append(c)
            save()
    save()
    write_report(res, a, os.path.join(a.out, "collider_examples.md"))
    print(open(os.path.join(a.out, "collider_examples.md")).read())


def write_report(res, a, path):
    cmd = (f"scripts/yade -n -x benchmarks/collider_examples.py --rounds {a.rounds} --blocks {a.blocks} "
           f"--threads {a.threads} --compare-steps {a.compare_steps}")
    out = ["# YADE's examples with VerletInsertionSortCollider", "",
           f"`{cmd}` on {machine.describe()}. Time per step: the fastest of {a.blocks} blocks in one run; the two "
           "colliders run in the order a b b a ...; the ratio is the median of the rounds' ratios.", "",
           "| example | threads | spheres | InsertionSortCollider s/step (rounds) | VerletInsertionSortCollider s/step (rounds) "
           "| ratio per round | median ratio | interactions in the container (YADE's, Verlet's) | memory [B/sphere] (YADE's, Verlet's) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for case in CASES:
        for t in sorted({r["threads"] for r in res["timing"] if r["case"] == case}):
            rows = {c: [r for r in res["timing"] if r["case"] == case and r["threads"] == t and r["key"][1] == c]
                    for c in COLLIDERS}
            rows = {c: sorted(v, key=lambda r: r["key"][3]) for c, v in rows.items()}
            ratios = [v["seconds_per_step"] / y["seconds_per_step"] for y, v in zip(rows["yade"], rows["verlet"])]
            if not ratios:
                continue
            y, v = rows["yade"][-1], rows["verlet"][-1]
            out.append(f"| {case} | {t} | {y['n_spheres']:,} | "
                       f"{', '.join('%.5f' % r['seconds_per_step'] for r in rows['yade'])} | "
                       f"{', '.join('%.5f' % r['seconds_per_step'] for r in rows['verlet'])} | "
                       f"{', '.join('%.3f' % x for x in ratios)} | {median(ratios):.3f} | "
                       f"{y['interactions']['total']:,}, {v['interactions']['total']:,} | "
                       f"{median(r['bytes_per_sphere'] for r in rows['yade']):,.0f}, "
                       f"{median(r['bytes_per_sphere'] for r in rows['verlet']):,.0f} |")
    out += ["", "## The same results?", "",
            "Both colliders from the same start, the same steps at 1 thread; the final states compared.", "",
            "| example | steps | real interactions (YADE's, Verlet's) | same pairs | max position difference / smallest radius "
            "| max contact-force difference / largest normal force |", "|---|---|---|---|---|---|"]
    for c in res["compare"]:
        f = c.get("max_dforce_over_max_fn")
        out.append(f"| {c['key'][0]} | {c['step']:,} | {c['real_a']:,}, {c['real_b']:,} | "
                   f"{'yes' if c['same_pairs'] else 'no (%d only with YADE, %d only with Verlet)' % (c['pairs_only_a'], c['pairs_only_b'])} | "
                   f"{c['max_dpos_over_rmin']:.2g} | {'' if f is None else '%.2g' % f} |")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
