"""Quasi-static check of an accelerated shear test against a slower reference: peak tau/sigma_n
and eps_n at eps_s = 10 % of both records, their relative differences (criterion: both below
3 %), and the steps (and wall seconds) each test took, so the speed-up the faster one buys.

Run:  scripts/yade -n -x benchmarks/quasi_static_check.py REF_DIR FAST_DIR [OUT_PREFIX]
      REF_DIR, FAST_DIR: two `scripts/geogrid shear` output directories of the same sample
      (same preset and seed; e.g. the preset's velocity and --velocity 4 x that, both with the
      same --servo-integral-steps). A reference still running (or stopped at a checkpoint) is
      compared over the shear both have reached, and the criterion is left open.
      OUT_PREFIX: writes OUT_PREFIX.md (the tables below) and OUT_PREFIX.png (both curves).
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
                sigma_n=(min(r["normal_stress_kPa"] for r in rows[1:]), max(r["normal_stress_kPa"] for r in rows[1:])))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    ref, fast = load(argv[1]), load(argv[2])
    out = argv[3] if len(argv) > 3 else None
    for k in ("preset", "seed", "grid", "normal_stress_Pa", "friction", "servo_integral_steps"):
        a, b = ref["state"]["case"].get(k), fast["state"]["case"].get(k)
        if a != b:
            sys.exit(f"quasi_static_check.py: the runs differ in {k} ({a!r} against {b!r}): expected two rates of "
                     "one case")
    common = min(ref["rows"][-1]["shear_strain"], fast["rows"][-1]["shear_strain"], EPS_10)
    complete = common >= EPS_10 - ROW_TOL
    fr, ff = figures(ref, common), figures(fast, common)
    v = [velocity(r) for r in (ref, fast)]
    lines = [f"# Quasi-static check: {fast['dir']} against {ref['dir']}", "",
             f"case: {json.dumps({k: ref['state']['case'][k] for k in ('grid', 'preset', 'seed', 'normal_stress_Pa', 'servo_integral_steps')})}",
             f"shear velocity: reference {v[0]:.6g} m/s, accelerated {v[1]:.6g} m/s ({v[1] / v[0]:.3f} x)", "",
             f"compared over eps_s = 0 - {100 * common:.2f} %" + ("" if complete else
                                                                 " (the reference has not reached 10 %: criterion open)"),
             "", "| | reference | accelerated | difference |", "|---|---|---|---|"]
    dpeak = ff["peak"] / fr["peak"] - 1
    den = ff["en_end"] / fr["en_end"] - 1 if fr["en_end"] != 0 else math.inf
    lines += [f"| peak tau/sigma_n | {fr['peak']:.4f} (eps_s {100 * fr['strain_at_peak']:.2f} %) | "
              f"{ff['peak']:.4f} (eps_s {100 * ff['strain_at_peak']:.2f} %) | {100 * dpeak:+.2f} % |",
              f"| eps_n at eps_s = {100 * common:.2f} % | {fr['en_end']:.5f} | {ff['en_end']:.5f} | {100 * den:+.2f} % |",
              f"| sigma_n over the rows [kPa] | {fr['sigma_n'][0]:.2f} - {fr['sigma_n'][1]:.2f} | "
              f"{ff['sigma_n'][0]:.2f} - {ff['sigma_n'][1]:.2f} | |",
              f"| steps of shear | {fr['steps']:,} | {ff['steps']:,} | speed-up {fr['steps'] / ff['steps']:.2f} x |"]
    if ref["summary"] and fast["summary"]:
        lines.append(f"| wall seconds (whole test, summed over sessions) | {ref['summary']['seconds']:.0f} | "
                     f"{fast['summary']['seconds']:.0f} | |")
    if complete:
        ok = abs(dpeak) < CRITERION and abs(den) < CRITERION
        lines += ["", f"criterion (|difference| < {100 * CRITERION:g} % in both): {'met' if ok else 'not met'}"]
    lines += ["", "| eps_s % | tau/sigma_n ref | tau/sigma_n acc | eps_n ref | eps_n acc |", "|---|---|---|---|---|"]
    by_mm = {round(r["shear_displacement_mm"]): r for r in fast["rows"]}
    for r in ref["rows"]:
        q = by_mm.get(round(r["shear_displacement_mm"]))
        if q is not None and r["shear_strain"] <= common + ROW_TOL:
            lines.append(f"| {100 * r['shear_strain']:.2f} | {r['stress_ratio']:.3f} | {q['stress_ratio']:.3f} | "
                         f"{r['normal_strain']:.5f} | {q['normal_strain']:.5f} |")
    text = "\n".join(lines) + "\n"
    print(text, flush=True)
    if out:
        with open(out + ".md", "w") as fh:
            fh.write(text)
        plots.shear_curves([(os.path.join(ref["dir"], "results.csv"), "reference"),
                            (os.path.join(fast["dir"], "results.csv"), "accelerated")], out + ".png",
                           title="quasi-static check")


if __name__ == "__main__":
    main(sys.argv)
