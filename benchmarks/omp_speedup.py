"""The OpenMP speed-up of the quick shear test (2 threads over 1), with the machine's own state
next to every timed block.

Run:  python3 benchmarks/omp_speedup.py --sample DIR [--rounds 6] [--steps 300] [--blocks 4] [--out DIR]
  --sample  a shear run's output directory (prepared.yade.gz, state.json), as for throughput.py
  --out     where omp_speedup.json (after every run; the same command goes on after an
            interruption) and omp_speedup.md go (default benchmarks/results/omp_speedup)

The sample is consolidated to 6.7 kPa once; then, in rounds that alternate the order (1 then
2 threads, 2 then 1), the shear test with this package's stack runs in a YADE process of its
own (throughput_case.py shear-quick) for `blocks` timed blocks of `steps` steps, and before
each block and after the last, a probe (omp_probe.py) times the same compute-bound work on
1 thread and on 2 and the memory latency on 1 and on 2. On this virtual machine the speed
of the two virtual CPUs changes from minute to minute with what the host runs beside them;
the probe tells, for every block,
whether the two CPUs gave two full cores at that moment (the probe's 2-thread speed-up) and
how fast one of them was (its 1-thread time). The report gives the speed-up over all blocks
and over the blocks run with two full cores (probe speed-up >= 1.8 before and after a
2-thread block; probe 1-thread time within 10 % of its best before and after a 1-thread
block).
"""
import argparse
import json
import os
from statistics import median
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from throughput import check_args, run_case  # noqa: E402

sys.path.insert(0, os.path.join(here, "..", "py"))
from yade_geogrid.analysis.run_folder import RunFolder  # noqa: E402  (the standard library only)

FULL_CORES = 1.8     # probe speed-up at or above which the two CPUs counted as two full cores
ONE_CORE_SLACK = 1.1  # a 1-thread block counts as clean when the probe's 1-thread time is within this of its best


def blocks_of(runs, threads):
    """(seconds per step, probe before, probe after) of every block of the runs at `threads`."""
    out = []
    for r in runs:
        if r["threads"] != threads:
            continue
        p = r["probe_s"]
        out += [(b / r["steps"], p[k], p[k + 1]) for k, b in enumerate(r["block_s"])]
    return out


def report(runs):
    t1_best = min(p[0] for r in runs for p in r["probe_s"])
    one, two = blocks_of(runs, 1), blocks_of(runs, 2)
    full = lambda p: p[0] / p[1] >= FULL_CORES   # p: [compute s 1 thread, 2 threads, latency ns 1, 2]
    fast = lambda p: p[0] <= ONE_CORE_SLACK * t1_best
    one_clean = [s for s, a, b in one if fast(a) and fast(b)]
    two_full = [s for s, a, b in two if full(a) and full(b)]
    two_shared = [s for s, a, b in two if not full(a) and not full(b)]
    lines = ["# OpenMP speed-up of the quick shear test (this package's stack), 2 threads over 1", "",
             "Produced by `python3 benchmarks/omp_speedup.py`. Probe: the same compute-bound work on 1 thread and",
             "on 2 (benchmarks/omp_probe.py), before every block and after the last.", "",
             "| run | threads | s per step, each block | probe 1-thread ms | probe speed-up | probe latency ns, 1 / 2 threads |",
             "|---|---|---|---|---|---|"]
    for k, r in enumerate(runs):
        lines.append(f"| {k + 1} | {r['threads']} | " + " ".join(f"{b / r['steps']:.4f}" for b in r["block_s"])
                     + " | " + " ".join(f"{p[0] * 1e3:.0f}" for p in r["probe_s"])
                     + " | " + " ".join(f"{p[0] / p[1]:.2f}" for p in r["probe_s"])
                     + " | " + " ".join(f"{p[2]:.0f}/{p[3]:.0f}" for p in r["probe_s"]) + " |")
    # each round: one run at 1 thread and one at 2, back to back
    rounds = [(a, b) if a["threads"] == 1 else (b, a) for a, b in zip(runs[0::2], runs[1::2])]
    per_round = [median(a["block_s"]) / a["steps"] / (median(b["block_s"]) / b["steps"]) for a, b in rounds]

    def ratio(a, b):
        return f"{median(a) / median(b):.2f} ({len(a)} / {len(b)} blocks)" if a and b else "n/a (no such blocks)"
    s1, s2 = [s for s, _, _ in one], [s for s, _, _ in two]
    lines += ["", f"- all blocks: median {median(s1):.4f} s per step at 1 thread, {median(s2):.4f} at 2: speed-up "
              + ratio(s1, s2) + f"; fastest blocks {min(s1):.4f} / {min(s2):.4f}: {min(s1) / min(s2):.2f}",
              "- per round (median block at 1 thread over median block at 2, the two runs back to back): "
              + ", ".join(f"{x:.2f}" for x in per_round) + (f"; median {median(per_round):.2f}" if per_round else ""),
              f"- blocks with two full cores (probe >= {FULL_CORES} around a 2-thread block, probe 1-thread time within "
              f"{ONE_CORE_SLACK:g} x its best {t1_best * 1e3:.1f} ms around a 1-thread block): speed-up " + ratio(one_clean, two_full),
              f"- 2-thread blocks with the probe below {FULL_CORES} before and after (the two CPUs not two full cores), "
              "against the clean 1-thread blocks: speed-up " + ratio(one_clean, two_shared)]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", required=True, help="a shear run's directory (prepared.yade.gz, state.json)")
    ap.add_argument("--rounds", type=int, default=6, help="rounds of one 1-thread and one 2-thread run (default 6)")
    ap.add_argument("--steps", type=int, default=300, help="steps per timed block (default 300)")
    ap.add_argument("--blocks", type=int, default=4, help="timed blocks per run (default 4)")
    ap.add_argument("--out", default=os.path.join(here, "results", "omp_speedup"))
    a = ap.parse_args()
    check_args(a, ("rounds", "steps", "blocks"))
    os.makedirs(a.out, exist_ok=True)
    density = RunFolder(a.sample).read_state().density_kg_m3
    path, scene = os.path.join(a.out, "omp_speedup.json"), os.path.join(a.out, "consolidated.yade.gz")
    runs = json.load(open(path))["runs"] if os.path.exists(path) else []
    if not os.path.exists(scene + ".json"):
        print(f"consolidating {a.sample} to 6.7 kPa -> {scene}", flush=True)
        run_case("consolidate", dict(sample=a.sample, out=scene), 2)
    plan = [t for k in range(a.rounds) for t in ((1, 2) if k % 2 == 0 else (2, 1))]
    for k, t in enumerate(plan):
        if k < len(runs):
            continue   # done in an earlier invocation
        args = dict(scene=scene, sample=a.sample, stack="package", steps=a.steps, blocks=a.blocks,
                    density_kg_m3=density, probe=True, round=k // 2)
        runs.append(run_case("shear-quick", args, t))
        with open(path, "w") as fh:
            json.dump(dict(runs=runs), fh, indent=1)
    text = report(runs)
    with open(os.path.join(a.out, "omp_speedup.md"), "w") as fh:
        fh.write(text)
    print(text)
    for f in (scene, scene + ".json"):
        if os.path.exists(f):
            os.remove(f)


if __name__ == "__main__":
    main()
