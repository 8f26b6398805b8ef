"""The campaign's report from its run folders alone, with numpy and matplotlib (no YADE):

    python3 -m yade_geogrid.analysis.report RUNS_DIR      (with the checkout's py/ on PYTHONPATH)
    scripts/geogrid report RUNS_DIR              (the same, inside YADE)

RUNS_DIR holds one folder per run, <group>_s<seed> (the campaign's names), each with the
small files a shear test writes (results.csv, fabric.csv, polar.csv, force_profile_<pct>.csv,
grid_strain_<pct>.csv.gz, summary.json); RUNS_DIR/REPORT.md, report.json and the figures are
written there.
"""
import json
import os
import sys

import numpy as np

from . import findings, plots, records
from .run_folder import RunFolder


def case_figures(path):
    """records.shear_figures of one results.csv (eps_n at eps_s = 10 %, or at the end when the
    record is shorter: then reached_10pct is false), and anchors_from_balance: whether the
    record's shear force is the drive of the moving half (records.read_shear_record)."""
    rows = records.read_shear_record(path)
    return dict(records.shear_figures(rows), anchors_from_balance=any(r.get("anchors_from_balance") for r in rows))


def fold_axis_deg(theta):
    """An axis's angle [deg] folded into [-90, 90) (an angle already there is returned as it is)."""
    return theta if -90.0 <= theta < 90.0 else (theta + 90.0) % 180.0 - 90.0


def micromechanics_table(runs):
    """Per group, the micromechanics of its runs' summary.json (records.micromechanics_figures) as
    {column: (mean, sample standard deviation; nan for one run) or None}: theta_r at eps_s =
    0, 5, 10 % (folded into [-90, 90) degrees, fold_axis_deg), the layers' mean contact
    forces at 5 %, a grid's strains at 5 and 10 %. Groups without a finished run are left
    out."""
    keys = [(f"theta_r {p} %", "force_principal_direction_deg", (str(p),)) for p in (0, 5, 10)]
    keys += [(f"F {layer} 5 %", "layer_mean_contact_force_N", ("5", layer)) for layer in ("shear_plane", "top", "bottom")]
    keys += [(f"grid {k} {p} %", "grid_strain_pct", (str(p), k)) for p in (5, 10) for k in ("max", "mean")]
    out = {}
    for group, rs in runs.items():
        sums = [sm for sm in (read_summary(d) for _, d in sorted(rs)) if sm is not None]
        if not sums:
            continue
        row = {}
        for col, key, sub in keys:
            vals = []
            for sm in sums:
                v = sm.get(key)
                for k in sub:
                    v = v.get(k) if isinstance(v, dict) else None
                if v is not None:
                    # a principal direction is an axis (theta and theta + 180 are one):
                    # folded into [-90, 90) so that 1 and 179 degrees average to 0, not 90
                    vals.append(fold_axis_deg(float(v)) if key == "force_principal_direction_deg" else float(v))
            row[col] = (float(np.mean(vals)), float(np.std(vals, ddof=1)) if len(vals) > 1 else float("nan")) if vals else None
        out[group] = row
    return out


def read_summary(run_dir):
    """A run's summary.json as a dict, or None for a run that has not finished."""
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)


#: what a run's summary.json says of its settings: (name, where, default for a summary
#: written before the key existed); a campaign's runs should all share them
SETTINGS = (("preset", ("case", "preset"), None), ("inertial_number", ("case", "inertial_number"), None),
            ("stiffness_number", ("case", "stiffness_number"), None),
            ("contact_damping_ratio", ("case", "contact_damping_ratio"), None),
            ("mass_scaling", ("case", "mass_scaling"), None), ("servo_integral_steps", ("case", "servo_integral_steps"), None),
            ("velocity_m_s", ("case", "velocity_m_s"), None), ("distance_m", ("case", "distance_m"), None),
            ("shear_damping", ("shear_damping",), None),
            ("time_stepper", ("levers", "time_stepper"), "GlobalStiffnessTimeStepper"),
            ("wall_thickness_m", ("geometry", "wall_thickness_m"), "not recorded"))


def run_settings(summary):
    """The SETTINGS of one run's summary as a dict (a key the summary lacks: its default)."""
    out = {}
    for name, path, default in SETTINGS:
        v = summary
        for k in path:
            v = v.get(k) if isinstance(v, dict) else None
        out[name] = default if v is None and default is not None else v
    return out


def settings_differences(runs):
    """For runs {group: [(seed, dir)]}: {setting: {value: [run names]}} of the settings whose
    values differ between the finished runs (empty when all share them)."""
    seen = {}
    for group, rs in runs.items():
        for seed, d in rs:
            sm = read_summary(d)
            if sm is None:
                continue
            for k, v in run_settings(sm).items():
                seen.setdefault(k, {}).setdefault(repr(v), []).append(f"{group}_s{seed}")
    return {k: vals for k, vals in seen.items() if len(vals) > 1}


def runs_table(runs):
    """Markdown rows of each run that has a summary: its seed, spheres, its preparation's and
    its test's (consolidation and shear) wall time [s] and its time stepper. A run's
    `seconds` (summary.json) sum every session of the run, its preparation included when the
    sample was prepared in it; the preparation's own are `sample.seconds`, and state.json says
    whether the sample came from a store instead (then the run did not pay for it). Without
    state.json the split is not known and the test's column shows the run's total, marked."""
    rows = []
    for g, rs in runs.items():
        for seed, d in sorted(rs):
            s = read_summary(d)
            if s is None:
                continue
            prep = (s.get("sample") or {}).get("seconds")
            state_path = os.path.join(d, "state.json")
            if os.path.exists(state_path):
                with open(state_path) as fh:
                    stored = json.load(fh).get("sample_from_store")
                test = f"{s['seconds'] - (prep if stored is None and prep is not None else 0):.0f}"
                prep_txt = "-" if prep is None else f"{prep:.0f}" + (" (store)" if stored else "")
            else:
                test, prep_txt = f"{s['seconds']:.0f} (run total)", "-" if prep is None else f"{prep:.0f}"
            rows.append(f"| {g} | {seed} | {s.get('n_spheres', '-')} | {prep_txt} | {test} | {run_settings(s)['time_stepper']} |")
    return rows


def prepared_unit_weight(run_dir):
    """The unit weight [kN/m^3] of a run's prepared sample (its summary.json's), or None."""
    v = ((read_summary(run_dir) or {}).get("sample") or {}).get("unit_weight_kN_per_m3")
    return None if v is None else float(v)


def pm(mean, sd, fmt, sd_fmt=None):
    """'mean +- sd' in the given formats; the mean alone when sd is nan (one seed)."""
    if np.isnan(sd):
        return format(mean, fmt)
    return f"{format(mean, fmt)} +- {format(sd, sd_fmt or fmt)}"


def report(out_dir, md_name="REPORT.md"):
    """From the runs' CSVs in out_dir/<group>_s<seed>/ alone: per group the replicate mean and
    spread (sample standard deviation; the range when two seeds) of the figures of
    case_figures, the curves tau/sigma_n and eps_n against eps_s with mean and min-max band
    over seeds (figures like the paper's Figs. 6-10), fabric evolution (Fig. 11) and the polar
    histograms at eps_s = 0, 5, 10 % of seed 1 (Fig. 12), the contact force against height at
    eps_s = 5 % (Fig. 9) and a grid's strain in plan at 5 and 10 % (Fig. 10) of the first seed,
    the micromechanics of the summaries (micromechanics_table), and a Markdown report. Returns
    the per-group table (dict)."""
    runs = {}
    for name in sorted(os.listdir(out_dir)):
        d = os.path.join(out_dir, name)
        if os.path.isfile(os.path.join(d, "results.csv")) and "_s" in name:
            group, seed = name.rsplit("_s", 1)
            if seed.isdigit():
                runs.setdefault(group, []).append((int(seed), d))
    if not runs:
        raise FileNotFoundError(f"no runs in {out_dir}: expected directories <group>_s<seed> holding results.csv")
    table = {}
    for group, rs in runs.items():
        figs = [case_figures(os.path.join(d, "results.csv")) for _, d in sorted(rs)]
        row = dict(seeds=[s for s, _ in sorted(rs)])
        for k in ("peak_stress_ratio", "shear_strain_at_peak", "mean_stress_ratio_2_10", "normal_strain_at_10pct",
                  "final_shear_strain"):
            v = np.array([f[k] for f in figs])
            row[k] = float(v.mean())
            row[k + "_sd"] = float(v.std(ddof=1)) if len(v) > 1 else float("nan")
        row["all_reached_10pct"] = all(f["reached_10pct"] for f in figs)
        row["anchors_from_balance"] = any(f["anchors_from_balance"] for f in figs)
        # the prepared sample's unit weight, from the summaries (None unless every seed has one)
        gammas = [prepared_unit_weight(d) for _, d in sorted(rs)]
        if gammas and all(g is not None for g in gammas):
            row["unit_weight_kN_m3"] = float(np.mean(gammas))
            row["unit_weight_kN_m3_sd"] = float(np.std(gammas, ddof=1)) if len(gammas) > 1 else float("nan")
        else:
            row["unit_weight_kN_m3"] = row["unit_weight_kN_m3_sd"] = None
        table[group] = row
    figures = []
    # the stress and friction studies in the order of sigma_n and of mu
    sets = [("unreinforced", [g for _, g in findings.by_value(table, findings.UNREINFORCED)]),
            ("friction", [g for _, g in findings.by_value(table, findings.FRICTION)]),
            ("reinforced_6.7kPa", [g for g in table if g.endswith("_6.7kPa")])]
    for title, groups in sets:
        if not groups:
            continue
        png = os.path.join(out_dir, f"shear_{title}.png")
        plots.shear_bands([(g, [os.path.join(d, "results.csv") for _, d in sorted(runs[g])]) for g in groups], png,
                          title=title.replace("_", " "))
        figures.append(png)
    fab = [(os.path.join(d, "fabric.csv"), g) for g in table for s, d in runs[g] if s == min(table[g]["seeds"])
           and os.path.exists(os.path.join(d, "fabric.csv")) and g.endswith("_6.7kPa")]
    if fab:
        png = os.path.join(out_dir, "fabric_6.7kPa.png")
        plots.fabric_evolution(fab, png, title="fabric, 6.7 kPa (first seed)")
        figures.append(png)
    for g in table:
        d = dict(runs[g])[min(table[g]["seeds"])]
        pol = os.path.join(d, "polar.csv")
        if os.path.exists(pol):
            snaps = records.read_polar(pol)
            if snaps:
                png = os.path.join(out_dir, f"polar_{g}.png")
                plots.polar_rose([(s, f"eps_s = {100 * e:g} %") for s, e in zip(snaps, records.SNAPSHOT_STRAINS)], png,
                                 title=f"{g}: contact normals")
                figures.append(png)
    first = {g: dict(runs[g])[min(table[g]["seeds"])] for g in table}
    prof = [(records.ForceProfile.read_csv(os.path.join(d, "force_profile_5.csv")), g) for g, d in first.items()
            if g.endswith("_6.7kPa") and os.path.exists(os.path.join(d, "force_profile_5.csv"))]
    if prof:
        png = os.path.join(out_dir, "force_profile_6.7kPa_5pct.png")
        plots.force_profile(prof, png, title="contact force against height, eps_s = 5 % (first seed)")
        figures.append(png)
    for g, d in first.items():
        for pct in (5, 10):
            path = RunFolder(d).grid_strain_csv(pct)
            if os.path.exists(path):
                png = os.path.join(out_dir, f"grid_strain_{g}_{pct}pct.png")
                plots.grid_strain_map(records.BondStrains.read_csv(path), png, title=f"{g}: grid strain, eps_s = {pct} % (first seed)")
                figures.append(png)
    micro = micromechanics_table(runs)
    lines = [f"# Direct shear campaign: {out_dir}", "",
             "Figures from the runs' CSVs (`scripts/geogrid report DIR`); mean +- sample standard deviation over the "
             "seeds (the value alone for one seed). eps_n is compression positive; when a run stopped before eps_s = 10 % its last value is used "
             "(column 'to 10 %'); gamma is the prepared sample's unit weight.", "",
             "| case | seeds | peak tau/sigma_n | eps_s at peak [%] | mean tau/sigma_n, eps_s 2-10 % | eps_n at 10 % [%] | to 10 % | "
             "gamma [kN/m^3] |",
             "|---|---|---|---|---|---|---|---|"]
    for g, r in table.items():
        lines.append(f"| {g} | {len(r['seeds'])} | {pm(r['peak_stress_ratio'], r['peak_stress_ratio_sd'], '.3f')} | "
                     f"{pm(100 * r['shear_strain_at_peak'], 100 * r['shear_strain_at_peak_sd'], '.2f')} | "
                     f"{pm(r['mean_stress_ratio_2_10'], r['mean_stress_ratio_2_10_sd'], '.3f')} | "
                     f"{pm(100 * r['normal_strain_at_10pct'], 100 * r['normal_strain_at_10pct_sd'], '.2f')} | "
                     f"{'yes' if r['all_reached_10pct'] else 'no'} | "
                     f"{'-' if r['unit_weight_kN_m3'] is None else pm(r['unit_weight_kN_m3'], r['unit_weight_kN_m3_sd'], '.2f')} |")
    differ = settings_differences(runs)
    if differ:
        lines += ["", "**These runs do not share their settings**, so their cases are not compared on equal terms: " +
                  "; ".join(f"{k}: " + ", ".join(f"{v} ({len(names)} runs: {', '.join(sorted(names))})"
                                                 for v, names in vals.items()) for k, vals in differ.items()) + "."]
    restored = [g for g, r in table.items() if r["anchors_from_balance"]]
    if restored:
        lines += ["", f"The records of {', '.join(restored)} were written before the shear force counted the force the "
                  "grid carries to its spheres secured to the fixed half: their shear force is the force driving the "
                  "moving half (the box's momentum balance, undamped shear; `records.read_shear_record`)."]
    found = findings.findings(table, [(g, p) for p, g in prof])
    if found:
        lines += ["", "## What the figures show", "",
                  "Made from the numbers above alone (`yade_geogrid.analysis.findings`): two cases are told apart when "
                  "their means differ by more than twice the standard error of the difference; with one seed the spread "
                  "is not known.", ""] + found
    if micro:
        cols = list(next(iter(micro.values())))
        lines += ["", "## Micromechanics", "",
                  "From the runs' `summary.json` (mean +- sample standard deviation over the seeds that have it): theta_r "
                  "of the contact forces [deg], the mean contact force [N] in the 20 mm layer at the shear plane (the "
                  "grid's) and in the sample's top and bottom 20 mm, and the grid's maximum and mean axial bond strain [%], "
                  "at eps_s = 0, 5, 10 %.", "",
                  "| case | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
        for g, row in micro.items():
            lines.append(f"| {g} | " + " | ".join("-" if v is None else pm(v[0], v[1], '.3g', '.2g') for v in row.values()) + " |")
        for g, row in micro.items():
            table[g]["micromechanics"] = row
    timed = runs_table(runs)
    if timed:
        lines += ["", "## Runs", "",
                  "Each run's wall time as its summary records it, summed over the sessions it ran in: the "
                  "sample's preparation ('store': prepared by another run, taken from the sample store), then the "
                  "test (consolidation and shear).", "",
                  "| case | seed | spheres | preparation [s] | test [s] | time stepper |", "|---|---|---|---|---|---|"] + timed
    lines += ["", "## Figures", ""] + [f"![{os.path.basename(f)}]({os.path.basename(f)})" for f in figures]
    with open(os.path.join(out_dir, md_name), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with open(os.path.join(out_dir, "report.json"), "w") as fh:
        json.dump(table, fh, indent=1)
    return table


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        sys.exit("usage: python3 -m yade_geogrid.analysis.report RUNS_DIR")
    table = report(argv[0])
    print(f"{len(table)} case(s): {os.path.join(argv[0], 'REPORT.md')}")


if __name__ == "__main__":
    main()
