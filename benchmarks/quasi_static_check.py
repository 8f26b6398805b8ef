"""The quasi-static protocol of a lever (a setting that makes the shear test cheaper): on
prepared samples, each sheared twice, once with the candidate setting and once with a
reference that differs in that lever only (4 x slower for the rate, 4 x the stiffness number,
no mass scaling, no dashpot), compare per sample

  - the mean tau/sigma_n over eps_s = 2-10 % (mean of the 1-mm rows in that window),
  - eps_n at eps_s = 10 % (interpolated between the rows),
  - the mean number of grain contacts during shear (fabric.csv's n_contacts, rows with
    eps_s > 0: the sphere-sphere contacts carrying a normal force, walls left out, i.e. the
    grain contacts of an unreinforced test),

as relative differences (candidate - reference) / |reference|. The lever is kept when, over
the samples, the mean relative difference is below 3 % for the first two figures and below
10 % for the contacts; each mean is given with Student's 95 % interval (samples - 1 degrees
of freedom) and the per-sample values. The steps and wall seconds of each run give the
speed-up.

Run (plain Python with numpy and matplotlib, as Debian's python3 that set-up equips; no YADE):
    /usr/bin/python3 benchmarks/quasi_static_check.py --name NAME --pair CAND_DIR:REF_DIR [--pair ...] [--out PREFIX]
  each pair: two `scripts/geogrid shear` output directories of one prepared sample;
  PREFIX.md, PREFIX.json and PREFIX.png are written (default benchmarks/results/levers/NAME).
Runs not yet at eps_s = 10 % are compared over the shear both have reached and the verdict
is left open.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

# the package's record statistics (numpy only), from this checkout
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "py"))
from yade_geogrid.analysis import records  # noqa: E402
from yade_geogrid.analysis.run_folder import RunFolder  # noqa: E402

LIMITS = {"mean_stress_ratio_2_10": 0.03, "normal_strain_at_10": 0.03, "mean_grain_contacts": 0.10}
LABELS = {"mean_stress_ratio_2_10": "mean tau/sigma_n over eps_s 2-10 %", "normal_strain_at_10": "eps_n at eps_s = 10 %",
          "mean_grain_contacts": "mean grain contacts during shear"}
# Student's t, two-sided 95 %, for 1-30 degrees of freedom; 1.96 beyond
T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


def run_figures(d, upto=records.EPS_N_AT):
    """The protocol's figures of one run directory, over eps_s <= upto (records.shear_figures,
    records.mean_grain_contacts)."""
    for f in ("results.csv", "fabric.csv", "state.json"):
        if not os.path.exists(os.path.join(d, f)):
            raise FileNotFoundError(f"{os.path.join(d, f)} not found: expected a shear run's output directory")
    rows = records.read_csv(os.path.join(d, "results.csv"))
    figs = records.shear_figures(rows, upto)
    state = RunFolder(d).read_state()
    es = np.array([r["shear_strain"] for r in rows])
    it = np.array([r["iteration"] for r in rows])
    within = es <= upto + records.STRAIN_TOLERANCE   # the steps and seconds to the shear compared (seconds: in proportion to the steps)
    steps = int(it[within][-1] - it[0])
    seconds = float(state.seconds) * steps / max(1, int(it[-1] - it[0]))
    return dict(dir=d, reached=figs["final_shear_strain"], mean_stress_ratio_2_10=figs["mean_stress_ratio_2_10"],
                normal_strain_at_10=figs["normal_strain_at_10pct"],
                mean_grain_contacts=records.mean_grain_contacts(records.read_csv(os.path.join(d, "fabric.csv")), upto),
                steps=steps, seconds=seconds, seed=state.case.get("seed"))


def mean_interval(values):
    """(mean, half-width of Student's 95 % interval) of a list; half-width nan for one value."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        return float(v.mean()), math.nan
    return float(v.mean()), T975[min(len(v) - 1, len(T975)) - 1] * float(v.std(ddof=1)) / math.sqrt(len(v))


def verdict(mean, half, limit, complete):
    if not complete:
        return "open (runs not at 10 %)"
    if math.isnan(half):
        return "kept (one sample)" if abs(mean) < limit else "dropped (one sample)"
    if abs(mean) < limit:
        return "kept" + ("" if abs(mean) + half < limit else f" (95 % interval reaches beyond {limit:.0%})")
    return "dropped"


def check(pairs):
    """Per pair the two runs' figures over the shear both reached and the relative differences;
    over the pairs the mean difference, its interval and the verdict per figure."""
    per = []
    for cand, ref in pairs:
        reach = min(run_figures(cand)["reached"], run_figures(ref)["reached"], records.WINDOW[1])
        c, r = run_figures(cand, reach), run_figures(ref, reach)
        diff = {k: (c[k] - r[k]) / abs(r[k]) if r[k] else math.nan for k in LIMITS}
        per.append(dict(candidate=c, reference=r, reached=reach, diff=diff,
                        speedup_steps=r["steps"] / c["steps"] if c["steps"] else math.nan,
                        speedup_seconds=r["seconds"] / c["seconds"] if c["seconds"] else math.nan))
    complete = all(p["reached"] >= records.WINDOW[1] - records.STRAIN_TOLERANCE for p in per)
    summary = {}
    for k, lim in LIMITS.items():
        m, h = mean_interval([p["diff"][k] for p in per])
        summary[k] = dict(mean=m, half_width=h, limit=lim, verdict=verdict(m, h, lim, complete))
    kept = complete and all(s["verdict"].startswith("kept") for s in summary.values())
    return dict(pairs=per, summary=summary, complete=complete, kept=kept)


def report(name, result, prefix, argv):
    lines = [f"# Lever: {name}", "", f"`/usr/bin/python3 benchmarks/quasi_static_check.py {' '.join(argv)}`", "",
             "Per sample: candidate and reference sheared from the same prepared sample; relative difference "
             "(candidate - reference) / |reference|. Over the samples: mean with Student's 95 % interval.", "",
             "| sample (candidate : reference) | reached eps_s | " + " | ".join(LABELS[k] for k in LIMITS)
             + " | speed-up (steps) |", "|---|---|" + "---|" * len(LIMITS) + "---|"]
    for p in result["pairs"]:
        c, r = p["candidate"], p["reference"]
        cells = [f"{c[k]:.4g} : {r[k]:.4g} ({100 * p['diff'][k]:+.2f} %)" for k in LIMITS]
        lines.append(f"| {os.path.basename(c['dir'])} : {os.path.basename(r['dir'])} | {100 * p['reached']:.1f} % | "
                     + " | ".join(cells) + f" | {p['speedup_steps']:.2f} |")
    lines += ["", "| figure | mean difference | 95 % interval | limit | verdict |", "|---|---|---|---|---|"]
    for k, s in result["summary"].items():
        iv = "-" if math.isnan(s["half_width"]) else f"{100 * (s['mean'] - s['half_width']):+.2f} to {100 * (s['mean'] + s['half_width']):+.2f} %"
        lines.append(f"| {LABELS[k]} | {100 * s['mean']:+.2f} % | {iv} | {100 * s['limit']:.0f} % | {s['verdict']} |")
    lines += ["", f"Lever {'kept' if result['kept'] else ('dropped' if result['complete'] else 'not decided yet')}.", ""]
    os.makedirs(os.path.dirname(os.path.abspath(prefix)), exist_ok=True)
    with open(prefix + ".md", "w") as fh:
        fh.write("\n".join(lines))
    with open(prefix + ".json", "w") as fh:
        json.dump(result, fh, indent=1)
    plot(name, result, prefix + ".png")
    return "\n".join(lines)


def plot(name, result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, p in enumerate(result["pairs"]):
        for run, style in ((p["candidate"], "-"), (p["reference"], "--")):
            rows = records.read_csv(os.path.join(run["dir"], "results.csv"))
            es = [100 * r["shear_strain"] for r in rows]
            a.plot(es, [r["stress_ratio"] for r in rows], style, color=f"C{k}", lw=1,
                   label=f"{os.path.basename(run['dir'])}")
            b.plot(es, [100 * r["normal_strain"] for r in rows], style, color=f"C{k}", lw=1)
    a.set_xlabel("shear strain [%]"); a.set_ylabel("tau / sigma_n"); a.legend(fontsize=7)
    b.set_xlabel("shear strain [%]"); b.set_ylabel("normal strain [%] (compression +)")
    fig.suptitle(f"{name}: candidate (solid) against reference (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--name", required=True)
    ap.add_argument("--pair", action="append", required=True, help="CANDIDATE_DIR:REFERENCE_DIR")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    pairs = []
    for p in a.pair:
        if p.count(":") != 1:
            ap.error(f"--pair {p!r} is invalid: expected CANDIDATE_DIR:REFERENCE_DIR")
        pairs.append(tuple(p.split(":")))
    prefix = a.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", "levers", a.name)
    print(report(a.name, check(pairs), prefix, argv))


if __name__ == "__main__":
    main(sys.argv[1:])
