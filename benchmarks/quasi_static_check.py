"""Quasi-static check of an accelerated shear test against a slower reference: peak tau/sigma_n
and eps_n at eps_s = 10 % at both rates, their relative differences (criterion: both below
3 %), and the steps (and wall seconds) each test took, so the speed-up the faster one buys.

Run:  scripts/yade -n -x benchmarks/quasi_static_check.py REF_DIRS FAST_DIRS [OUT_PREFIX]
      REF_DIRS, FAST_DIRS: `scripts/geogrid shear` output directories, several separated by
      commas: realisations of one case (same preset, grid, normal stress, friction and servo;
      seeds or replicates) at the reference's rate and at the faster one (e.g. the preset's
      velocity and --velocity 4 x that). Runs still going (or stopped at a checkpoint) are
      compared over the shear all have reached, and the criterion is left open.
      OUT_PREFIX: writes OUT_PREFIX.md (the tables below) and OUT_PREFIX.png (the curves).

One test of a granular sample is one realisation: its peak and dilation scatter from test to
test, so a difference between two single tests may be noise. With more than one run at a rate
the script also gives the spread: the pooled standard deviation s of the runs about their
rate's mean (the same scatter assumed at both rates), the standard error of the relative
difference of the means, s * sqrt(1/n_ref + 1/n_fast) / |mean_ref| (first order in s), and
Student's 95 % interval about it. A figure is then shown within 3 % when the whole interval
lies inside +-3 %, shown beyond 3 % when it lies outside, and undecided otherwise, with the
number of runs per rate that would decide it if the means and the spread stay as measured
(the same interval with n runs at each rate; "-" when more than 10,000 or the difference is
3 % exactly).

Samples run at both rates (the same seed in both groups) are also compared in pairs: the
relative difference of the two rates on each sample (its accelerated runs' mean over its
reference runs' mean), whose mean, spread and Student interval (samples - 1 degrees of
freedom) leave out the scatter from one sample to the next, which the groups count against
the rate; with the same verdicts, and the number of samples that would decide them.
"""
import json
import math
import os
import sys

import numpy as np

from yade_geogrid import campaign, plots, shearbox as sb

CRITERION = 0.03     # relative difference allowed in peak tau/sigma_n and in eps_n at 10 %
EPS_10 = 0.10
ROW_TOL = 1e-5       # strain: a row lands up to one check interval (20 steps, < 1e-5 of strain) past its mm
SAME_CASE = ("preset", "grid", "normal_stress_Pa", "friction", "servo_integral_steps")
# Student's t, two-sided 95 % (0.975 quantile), for 1-30 degrees of freedom; 1.96 beyond.
T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


def t975(dof):
    return T975[dof - 1] if dof <= len(T975) else 1.96


def load(d):
    path = os.path.join(d, "results.csv")
    for f in (path, os.path.join(d, "state.json")):
        if not os.path.exists(f):
            sys.exit(f"quasi_static_check.py: {f} not found: expected a shear run's output directory")
    with open(os.path.join(d, "state.json")) as fh:
        state = json.load(fh)
    rows = sb.read_record(path)
    if len(rows) < 2:
        sys.exit(f"quasi_static_check.py: {path} holds {len(rows)} row(s): expected at least the 0 and 1 mm rows")
    summary = None
    if os.path.exists(os.path.join(d, "summary.json")):
        with open(os.path.join(d, "summary.json")) as fh:
            summary = json.load(fh)
    return dict(dir=d, state=state, rows=rows, summary=summary)


def velocity(run):
    """The run's shear velocity [m/s] (its case's, else its preset's inertial number's)."""
    return campaign.shear_velocity(campaign.ShearCase(**run["state"]["case"]), run["state"]["density_kg_m3"])


def figures(run, upto_strain):
    rows = [r for r in run["rows"] if r["shear_strain"] <= upto_strain + ROW_TOL]
    k = int(np.argmax([r["stress_ratio"] for r in rows]))
    es = [r["shear_strain"] for r in rows]
    en = [r["normal_strain"] for r in rows]
    return dict(peak=rows[k]["stress_ratio"], strain_at_peak=rows[k]["shear_strain"],
                en_end=float(np.interp(upto_strain, es, en)),
                steps=int(rows[-1]["iteration"] - rows[0]["iteration"]),
                sigma_n=(min(r["normal_stress_kPa"] for r in rows[1:]), max(r["normal_stress_kPa"] for r in rows[1:])),
                seconds=run["summary"]["seconds"] if run["summary"] else None)


def compare(ref_values, fast_values):
    """Relative difference of the means of two groups of one figure, with the pooled spread.

    Returns dict(mean_ref, mean_fast, diff, s, dof, se, half (t x se), verdict, runs_needed);
    s, se, half and runs_needed are None without degrees of freedom (one run per rate)."""
    r, f = np.asarray(ref_values, float), np.asarray(fast_values, float)
    mr, mf = float(r.mean()), float(f.mean())
    diff = mf / mr - 1 if mr != 0 else math.inf
    dof = len(r) + len(f) - 2
    out = dict(mean_ref=mr, mean_fast=mf, diff=diff, dof=dof, s=None, se=None, half=None, runs_needed=None)
    if dof == 0 or mr == 0:
        out["verdict"] = "undecided (one run per rate: no spread)" if dof == 0 else "undecided"
        return out
    s = math.sqrt((float(((r - mr) ** 2).sum()) + float(((f - mf) ** 2).sum())) / dof)
    se = s * math.sqrt(1 / len(r) + 1 / len(f)) / abs(mr)
    half = t975(dof) * se
    margin = abs(abs(diff) - CRITERION)
    # the fewest runs n per rate whose interval, t(2n - 2) s sqrt(2/n) / |mean|, fits inside the margin
    needed = fewest(lambda n: t975(2 * n - 2) * s * math.sqrt(2 / n) / abs(mr), margin)
    out.update(s=s, se=se, half=half, verdict=verdict(diff, half), runs_needed=needed)
    return out


def fewest(half_width, margin):
    """The fewest n in 2-10,000 whose 95 % half-width half_width(n) fits inside the margin, else None."""
    return next((n for n in range(2, 10001) if half_width(n) < margin), None)


def interval_text(diff, half, dof):
    """The 95 % interval diff +- half in per cent, with its t and degrees of freedom; "-" without one."""
    if half is None:
        return "-"
    return f"{100 * (diff - half):+.2f} to {100 * (diff + half):+.2f} % (t = {t975(dof):.3f}, {dof} dof)"


def verdict(diff, half):
    """Whether the 95 % interval diff +- half lies inside +-3 %, outside it, or across it."""
    if abs(diff) + half < CRITERION:
        return "within 3 %"
    if abs(diff) - half >= CRITERION:
        return "beyond 3 %"
    return "undecided"


def paired(ref_by_seed, fast_by_seed):
    """Per-sample relative differences of one figure, {seed: [values]} at each rate, over the
    seeds present at both: dict(seeds, diffs, mean, s, half, verdict, samples_needed); s, half
    and samples_needed are None with one sample, or when a sample's reference mean is 0 (its
    difference is then infinite, as in compare)."""
    seeds = sorted(set(ref_by_seed) & set(fast_by_seed))
    ref_means = [float(np.mean(ref_by_seed[k])) for k in seeds]
    diffs = [float(np.mean(fast_by_seed[k])) / m - 1 if m != 0 else math.inf for k, m in zip(seeds, ref_means)]
    out = dict(seeds=seeds, diffs=diffs, mean=float(np.mean(diffs)), s=None, half=None, samples_needed=None,
               verdict="undecided (one sample at both rates: no spread)")
    if 0 in ref_means:
        out["verdict"] = "undecided (a sample's reference mean is 0: no relative difference)"
        return out
    if len(diffs) < 2:
        return out
    s = float(np.std(diffs, ddof=1))
    half = t975(len(diffs) - 1) * s / math.sqrt(len(diffs))
    margin = abs(abs(out["mean"]) - CRITERION)
    needed = fewest(lambda n: t975(n - 1) * s / math.sqrt(n), margin)
    out.update(s=s, half=half, verdict=verdict(out["mean"], half), samples_needed=needed)
    return out


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    refs = [load(d) for d in argv[1].split(",") if d]
    fasts = [load(d) for d in argv[2].split(",") if d]
    if not refs or not fasts:
        sys.exit("quasi_static_check.py: expected at least one run directory at each rate")
    out = argv[3] if len(argv) > 3 else None
    first = refs[0]
    for run in refs[1:] + fasts:
        for k in SAME_CASE:
            a, b = first["state"]["case"].get(k), run["state"]["case"].get(k)
            if a != b:
                sys.exit(f"quasi_static_check.py: {run['dir']} and {first['dir']} differ in {k} ({b!r} against {a!r}): "
                         "expected realisations of one case")
    for name, group in (("reference", refs), ("accelerated", fasts)):
        vs = sorted({round(velocity(r), 12) for r in group})
        if len(vs) > 1:
            sys.exit(f"quasi_static_check.py: the {name} runs have shear velocities {vs} m/s: expected one rate per group")
    v_ref, v_fast = velocity(refs[0]), velocity(fasts[0])
    common = min([r["rows"][-1]["shear_strain"] for r in refs + fasts] + [EPS_10])
    complete = common >= EPS_10 - ROW_TOL
    fr = [figures(r, common) for r in refs]
    ff = [figures(r, common) for r in fasts]
    case = {k: first["state"]["case"][k] for k in ("grid", "preset", "normal_stress_Pa", "servo_integral_steps")}
    lines = [f"# Quasi-static check: {', '.join(r['dir'] for r in fasts)} against {', '.join(r['dir'] for r in refs)}",
             "", f"case: {json.dumps(case)}",
             f"seeds: reference {[r['state']['case']['seed'] for r in refs]}, "
             f"accelerated {[r['state']['case']['seed'] for r in fasts]}",
             f"shear velocity: reference {v_ref:.6g} m/s, accelerated {v_fast:.6g} m/s ({v_fast / v_ref:.3f} x)", "",
             f"compared over eps_s = 0 - {100 * common:.2f} %" + ("" if complete else
                                                                 " (not every run has reached 10 %: criterion open)"),
             "", "| run | rate | peak tau/sigma_n (at eps_s) | eps_n at end | sigma_n over the rows [kPa] | steps of shear | wall s |",
             "|---|---|---|---|---|---|---|"]
    for name, group, figs in (("reference", refs, fr), ("accelerated", fasts, ff)):
        for run, g in zip(group, figs):
            secs = f"{g['seconds']:.0f}" if g["seconds"] is not None else "-"
            lines.append(f"| {run['dir']} | {name} | {g['peak']:.4f} ({100 * g['strain_at_peak']:.2f} %) | {g['en_end']:.5f} | "
                         f"{g['sigma_n'][0]:.2f} - {g['sigma_n'][1]:.2f} | {g['steps']:,} | {secs} |")
    cmp = {"peak tau/sigma_n": compare([g["peak"] for g in fr], [g["peak"] for g in ff]),
           f"eps_n at eps_s = {100 * common:.2f} %": compare([g["en_end"] for g in fr], [g["en_end"] for g in ff])}
    steps_ref, steps_fast = np.mean([g["steps"] for g in fr]), np.mean([g["steps"] for g in ff])
    lines += ["", f"runs: {len(refs)} reference, {len(fasts)} accelerated; speed-up {steps_ref / steps_fast:.2f} x "
              "(mean steps of shear)", "",
              "| | reference (mean) | accelerated (mean) | difference | pooled s | 95 % interval | verdict | runs per rate to decide |",
              "|---|---|---|---|---|---|---|---|"]
    fmt = {"peak tau/sigma_n": ".4f"}
    for label, c in cmp.items():
        f = fmt.get(label, ".5f")
        interval = interval_text(c["diff"], c["half"], c["dof"])
        lines.append(f"| {label} | {c['mean_ref']:{f}} | {c['mean_fast']:{f}} | {100 * c['diff']:+.2f} % | "
                     f"{format(c['s'], f) if c['s'] is not None else '-'} | {interval} | {c['verdict']} | "
                     f"{c['runs_needed'] if c['runs_needed'] is not None else '-'} |")
    if complete:
        point = all(abs(c["diff"]) < CRITERION for c in cmp.values())
        verdicts = [c["verdict"] for c in cmp.values()]
        if all(v == "within 3 %" for v in verdicts):
            shown = "met"
        elif any(v == "beyond 3 %" for v in verdicts):
            shown = "not met"
        else:
            shown = "undecided"
        lines += ["", f"criterion (|difference| < {100 * CRITERION:g} % in both), on the means: {'met' if point else 'not met'}; "
                  f"with their 95 % intervals: {shown}"]
    pairs = {}
    for label, key in (("peak tau/sigma_n", "peak"), (f"eps_n at eps_s = {100 * common:.2f} %", "en_end")):
        by_seed = [{}, {}]
        for k, (group, figs) in enumerate(((refs, fr), (fasts, ff))):
            for run, g in zip(group, figs):
                by_seed[k].setdefault(run["state"]["case"]["seed"], []).append(g[key])
        pairs[label] = paired(*by_seed)
    if pairs["peak tau/sigma_n"]["seeds"]:
        lines += ["", f"paired by sample (seeds at both rates: {pairs['peak tau/sigma_n']['seeds']}; the difference "
                  "of the two rates on each sample)", "",
                  "| | per-sample differences | mean | s | 95 % interval | verdict | samples to decide |",
                  "|---|---|---|---|---|---|---|"]
        for label, p in pairs.items():
            interval = interval_text(p["mean"], p["half"], len(p["diffs"]) - 1)
            spread = f"{100 * p['s']:.2f} %" if p["s"] is not None else "-"
            lines.append(f"| {label} | {', '.join(f'{100 * d:+.2f} %' for d in p['diffs'])} | {100 * p['mean']:+.2f} % | "
                         f"{spread} | {interval} | {p['verdict']} | "
                         f"{p['samples_needed'] if p['samples_needed'] is not None else '-'} |")
    lines += [""] + (["rows: the means of each rate's runs", ""] if len(refs) + len(fasts) > 2 else [])
    lines += ["| eps_s % | tau/sigma_n ref | tau/sigma_n acc | eps_n ref | eps_n acc |", "|---|---|---|---|---|"]
    by_mm = [{round(r["shear_displacement_mm"]): r for r in run["rows"]} for run in refs + fasts]
    for r in refs[0]["rows"]:
        mm = round(r["shear_displacement_mm"])
        qs = [m.get(mm) for m in by_mm]
        if any(q is None for q in qs) or r["shear_strain"] > common + ROW_TOL:
            continue
        qr, qf = qs[:len(refs)], qs[len(refs):]
        lines.append(f"| {100 * r['shear_strain']:.2f} | {np.mean([q['stress_ratio'] for q in qr]):.3f} | "
                     f"{np.mean([q['stress_ratio'] for q in qf]):.3f} | {np.mean([q['normal_strain'] for q in qr]):.5f} | "
                     f"{np.mean([q['normal_strain'] for q in qf]):.5f} |")
    text = "\n".join(lines) + "\n"
    print(text, flush=True)
    if out:
        with open(out + ".md", "w") as fh:
            fh.write(text)
        curves = [(os.path.join(r["dir"], "results.csv"), f"reference {os.path.basename(os.path.normpath(r['dir']))}")
                  for r in refs]
        curves += [(os.path.join(r["dir"], "results.csv"), f"accelerated {os.path.basename(os.path.normpath(r['dir']))}")
                   for r in fasts]
        plots.shear_curves(curves, out + ".png", title="quasi-static check")


if __name__ == "__main__":
    main(sys.argv)
