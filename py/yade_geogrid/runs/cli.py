"""The command line of the package (scripts/geogrid): one subcommand per stage of the
pipeline. Every argument is checked before any simulation time is spent."""
import argparse
import json
import os
import sys
import time


def _number(s, kind):
    try:
        return kind(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{s!r} is not {'an integer' if kind is int else 'a number'}") from None


def _positive_int(s):
    v = _number(s, int)
    if v < 1:
        raise argparse.ArgumentTypeError(f"{s} is invalid: expected an integer >= 1")
    return v


def _out_dir(path):
    os.makedirs(path, exist_ok=True)
    return path


def cmd_sample(a):
    from ..procedures import subballast
    p = subballast.preset(a.preset)
    if a.estimate:
        from . import estimate
        report = estimate.paper_cost(p, seed=a.seed, out_dir=a.out)
        print(json.dumps(report, indent=1))
        return 0
    from .sample import make_sample
    summary = make_sample(p, a.seed, _out_dir(a.out))
    print(json.dumps({k: summary[k] for k in ("n_clumps", "n_spheres", "unit_weight_kN_per_m3", "porosity", "seconds")},
                     indent=1))
    return 0


def cmd_grid(a):
    from ..geometry import sheets
    from ..analysis import plots
    from ..scene import bonds
    from ..procedures import grids
    from yade import O, utils
    spec = sheets.grid(a.grid)
    out = _out_dir(a.out)
    t0 = time.time()
    sheet = sheets.build_sheet(spec)
    O.reset()
    gb = grids.add_sheet(sheet, 0.0, grids.materials_for(spec.name, a.uncalibrated))
    O.engines = bonds.engines()
    O.dt = utils.PWaveTimeStep()   # replaced by the bonded spheres' critical step once bonded
    n_bonds = grids.bond_sheet(gb)
    summary = grids.grid_summary(sheet, n_bonds)
    summary["seconds"] = time.time() - t0
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    plots.grid_top_view(sheet, os.path.join(out, "top_view.png"))
    print(json.dumps({k: summary[k] for k in ("grid", "n_spheres", "paper_spheres", "n_bonds", "open_area_percent",
                                              "target_open_area_percent", "aperture_mm", "seconds")}, indent=1))
    return 0


def cmd_tensile(a):
    from ..geometry import sheets
    from ..analysis import plots
    from ..procedures import grids, tensile
    spec = sheets.grid(a.grid)
    out = _out_dir(a.out)
    setup = tensile.TensileSetup(strain_rate_per_s=a.strain_rate)
    params = grids.materials_for(spec.name, a.uncalibrated)
    r = tensile.tensile_test(spec.name, params, setup, csv_path=os.path.join(out, "tensile.csv"))
    summary = r.summary(spec)
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    plots.tensile_curves([(r.strain, r.tension_kN_per_m, spec.name, spec)], os.path.join(out, "tensile.png"),
                         title=f"{spec.name}: pb_kn = pb_ks = {params.pb_kn_Pa_m:.3g} Pa/m")
    print(json.dumps({k: summary[k] for k in ("grid", "pb_kn_Pa_m", "tension_at_2pct_kN_per_m", "tension_at_5pct_kN_per_m",
                                              "target_tension_at_5pct_kN_per_m", "ultimate_kN_per_m",
                                              "target_ultimate_kN_per_m", "strain_at_ultimate", "seconds")}, indent=1))
    return 0


def cmd_calibrate(a):
    from ..geometry import sheets
    from ..procedures import tensile
    names = sorted(sheets.GRIDS) if a.grid == "all" else [sheets.grid(a.grid).name]
    out = _out_dir(a.out)
    results = {}
    for name in names:
        r = tensile.calibrate(name, tensile.TensileSetup(strain_rate_per_s=a.strain_rate), tolerance=a.tolerance)
        results[name] = r
        with open(os.path.join(out, "calibration.json"), "w") as fh:   # rewritten after every grid
            json.dump(results, fh, indent=1)
        if a.save:
            print(f"  saved to {tensile.save_calibration(r, a.save)}", flush=True)
    print(json.dumps({n: {k: r[k] for k in ("pb_kn_Pa_m", "tension_at_5pct_kN_per_m", "target_kN_per_m")}
                      for n, r in results.items()}, indent=1))
    return 0


def _test_settings(a):
    """The ShearCase fields that the options of _add_test_settings set."""
    from ..scene import materials
    damping = a.contact_damping
    if a.restitution is not None:
        if damping is not None:
            raise ValueError("--contact-damping and --restitution both given: expected one of them")
        damping = materials.damping_ratio(a.restitution)
    return dict(servo_integral_steps=a.servo_integral_steps, checkpoint_mm=a.checkpoint_mm,
                inertial_number=a.inertial_number, stiffness_number=a.stiffness_number, contact_damping_ratio=damping,
                mass_scaling=None if a.mass_scaling is None else a.mass_scaling == "on")


def _samples_dir(a):
    return a.samples or os.environ.get("GEOGRID_SAMPLES") or None


def cmd_shear(a):
    from . import direct_shear
    case = direct_shear.ShearCase(grid=a.grid, normal_stress_Pa=a.normal_stress, preset=a.preset, seed=a.seed,
                              friction=a.friction, distance_m=a.distance / 1e3, velocity_m_s=a.velocity,
                              **_test_settings(a))
    summary = direct_shear.run_shear(case, _out_dir(a.out), samples_dir=_samples_dir(a))
    print(json.dumps({k: summary[k] for k in ("peak_stress_ratio", "shear_strain_at_peak", "normal_strain_at_10pct",
                                              "max_inertial_number", "n_clumps", "n_grid_spheres", "seconds")}, indent=1))
    return 0


def _source_dir():
    d = os.environ.get("GEOGRID_SOURCE_DIR")
    if not d or not os.path.isfile(os.path.join(d, "scripts", "yade-batch")):
        raise FileNotFoundError(f"GEOGRID_SOURCE_DIR = {d!r} is not a yade-geogrid checkout: run this through "
                                "scripts/geogrid")
    return d


def cmd_campaign(a):
    import subprocess
    from . import campaign
    groups = a.cases.split(",") if a.cases else None
    cases = campaign.paper_cases(a.preset, a.seeds, groups=groups, **_test_settings(a))
    out = _out_dir(os.path.abspath(a.out))
    table = os.path.join(out, "campaign.table")
    samples = _samples_dir(a)
    store = os.path.abspath(samples) if samples else None   # the jobs run elsewhere: an absolute path
    todo = campaign.write_table(cases, out, table, samples_dir=store)
    print(f"campaign: {len(cases)} runs ({len(cases) // a.seeds} cases x {a.seeds} seeds), {len(cases) - len(todo)} "
          f"already done; table {table}", flush=True)
    if todo and not a.table_only:
        src = _source_dir()
        os.makedirs(os.path.join(out, "logs"), exist_ok=True)
        campaign.keep_earlier_logs(os.path.join(out, "logs"), [r[0] for r in todo])
        cmd = [os.path.join(src, "scripts", "yade-batch"), "-j", str(a.jobs * a.job_threads), "--job-threads",
               str(a.job_threads), "--log", os.path.join(out, "logs", "@.log"), "--plot-update", "0",
               "--refresh", "300", table, os.path.join(os.path.dirname(os.path.abspath(__file__)), "campaign_job.py")]
        print("campaign: " + " ".join(cmd), flush=True)
        t0 = time.time()
        rc = subprocess.call(cmd)
        print(f"campaign: yade-batch exited with {rc} after {time.time() - t0:.0f} s", flush=True)
        todo = campaign.write_table(cases, out, table, samples_dir=store)
        if todo:
            print(f"campaign: {len(todo)} runs unfinished (see {out}/logs); the same command resumes them",
                  file=sys.stderr)
            return 1
    if not a.table_only:
        from ..analysis import report
        report.report(out)
        print(f"campaign: report {os.path.join(out, 'REPORT.md')}")
    return 0


def cmd_report(a):
    from ..analysis import report
    if not os.path.isdir(a.dir):
        raise FileNotFoundError(f"{a.dir} is not a directory: expected a campaign's --out")
    table = report.report(a.dir)
    print(json.dumps(table, indent=1))
    print(f"report: {os.path.join(a.dir, 'REPORT.md')}")
    return 0


def cmd_collect(a):
    from ..analysis.run_folder import collect_finished
    names = collect_finished(a.dir, a.dest)
    print(f"collect: {len(names)} finished run(s) of {a.dir} copied to {a.dest}: " + ", ".join(names))
    print(f"next: scripts/geogrid report {a.dest}")
    return 0


def _grid_name(*extra):
    """An argparse type accepting the grids' names and the extra words given (e.g. "none")."""
    def check(s):
        from ..geometry import sheets
        choices = tuple(extra) + tuple(sorted(sheets.GRIDS))
        if s not in choices:
            raise argparse.ArgumentTypeError(f"{s!r} is unknown: expected one of {', '.join(choices)}")
        return s
    return check


def _positive_float(s):
    v = _number(s, float)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"{s} is invalid: expected a number > 0")
    return v


def _non_negative_float(s):
    v = _number(s, float)
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"{s} is invalid: expected a number >= 0")
    return v


def _add_test_settings(p):
    """The options a test's settings take, the same for `shear` and for every case of `campaign`."""
    p.add_argument("--servo-integral-steps", type=_non_negative_float, default=400.0,
                   help="the normal-stress servo's integral part during the shear, over this many steps "
                        "(NormalStressServo.integralSteps; 0: none; default 400)")
    p.add_argument("--checkpoint-mm", type=_positive_float, default=5.0,
                   help="save the scene every this many mm of shear [mm] (what an interrupted run resumes from; "
                        "part of the case, so a run is resumed with its own value; default 5)")
    p.add_argument("--inertial-number", type=_positive_float, default=None,
                   help="the shear's inertial number over the shear band (default: the preset's)")
    p.add_argument("--stiffness-number", type=_positive_float, default=None,
                   help="contact stiffness from kappa = kn / (sigma_n d50), the same at every normal stress "
                        "(default: the preset's)")
    p.add_argument("--contact-damping", type=_non_negative_float, default=None,
                   help="critical-damping ratio in [0, 1] of the grains' normal contact dashpots (default: the preset's)")
    p.add_argument("--restitution", type=_positive_float, default=None,
                   help="the same as a coefficient of restitution in (0, 1]")
    p.add_argument("--mass-scaling", choices=("on", "off"), default=None,
                   help="grains finer than d50 with the mass of a d50 grain, weight true (default: the preset's)")
    p.add_argument("--samples", default=None,
                   help="a store of prepared samples (by preset, grid, seed): a test starts from its sample there, and "
                        "one prepared here goes there (default: $GEOGRID_SAMPLES, else none)")


def parser():
    ap = argparse.ArgumentParser(prog="scripts/geogrid", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sample", help="generate, compact and relax a subballast sample in the shear box")
    s.add_argument("--preset", default="quick", help="sample preset: quick (default), interface or paper")
    s.add_argument("--seed", type=_positive_int, default=1, help="random seed (default 1)")
    s.add_argument("--out", required=True, help="output directory (created if needed)")
    s.add_argument("--estimate", action="store_true",
                   help="do not build the full sample: count its grains and spheres and estimate its memory and cost "
                        "per step from a measured sub-volume")
    s.set_defaults(fn=cmd_sample)
    g = sub.add_parser("grid", help="build a geogrid sheet for the box: counts, apertures, open area, top view")
    g.add_argument("--grid", required=True, type=_grid_name(), help="BG1, BG2 or TG3")
    g.add_argument("--out", required=True, help="output directory (created if needed)")
    g.add_argument("--uncalibrated", action="store_true", help="Table 2's bond stiffness instead of the calibrated one")
    g.set_defaults(fn=cmd_grid)
    t = sub.add_parser("tensile", help="DEM tensile test of a geogrid to failure: curve CSV, PNG, summary")
    t.add_argument("--grid", required=True, type=_grid_name(), help="BG1, BG2 or TG3")
    t.add_argument("--out", required=True, help="output directory (created if needed)")
    t.add_argument("--strain-rate", type=_positive_float, default=10.0, help="strain rate [1/s] (default 10)")
    t.add_argument("--uncalibrated", action="store_true", help="Table 2's bond stiffness instead of the calibrated one")
    t.set_defaults(fn=cmd_tensile)
    c = sub.add_parser("calibrate", help="calibrate the bond stiffness of a grid to Table 1's tension at 5 %% strain")
    c.add_argument("--grid", required=True, type=_grid_name("all"), help="BG1, BG2, TG3 or all")
    c.add_argument("--out", required=True, help="output directory (created if needed)")
    c.add_argument("--strain-rate", type=_positive_float, default=10.0, help="strain rate [1/s] (default 10)")
    c.add_argument("--tolerance", type=_positive_float, default=0.01, help="relative tolerance on T(5 %%) (default 0.01)")
    c.add_argument("--save", metavar="PATH", default=None,
                   help="merge the result into the calibration file PATH (created if needed), which the grid builders "
                        "use when GEOGRID_CALIBRATION=PATH is set")
    c.set_defaults(fn=cmd_calibrate)
    h = sub.add_parser("shear", help="one direct shear test (sample, grid, normal stress, 30 mm of shear); "
                                     "resumes an interrupted run in the same --out")
    h.add_argument("--grid", default="TG3", type=_grid_name("none"),
                   help="none, BG1, BG2 or TG3 (default TG3)")
    h.add_argument("--normal-stress", type=_positive_float, default=6.7e3, help="normal stress [Pa] (default 6700)")
    h.add_argument("--preset", default="quick", help="sample preset: quick (default), interface or paper")
    h.add_argument("--seed", type=_positive_int, default=1, help="random seed (default 1)")
    h.add_argument("--friction", type=_non_negative_float, default=None, help="grain friction mu (default Table 3's 0.85)")
    h.add_argument("--distance", type=_positive_float, default=30.0, help="shear displacement [mm] (default 30)")
    h.add_argument("--velocity", type=_positive_float, default=None,
                   help="shear velocity [m/s] (default: the preset's inertial number, 1e-3)")
    _add_test_settings(h)
    h.add_argument("--out", required=True, help="output directory (created if needed; a run there is resumed)")
    h.set_defaults(fn=cmd_shear)
    c = sub.add_parser("campaign", help="the paper's cases x seeds through yade-batch (resumable), then the report")
    c.add_argument("--preset", default="quick", help="sample preset: quick (default), interface or paper")
    c.add_argument("--seeds", type=_positive_int, default=3, help="seeds per case (default 3)")
    c.add_argument("--jobs", type=_positive_int, default=2, help="runs at a time (default 2)")
    c.add_argument("--job-threads", type=_positive_int, default=1, help="OpenMP threads per run (default 1)")
    c.add_argument("--table-only", action="store_true", help="write DIR/campaign.table and stop (e.g. for a cluster)")
    c.add_argument("--cases", default=None,
                   help="comma-separated case names to run, e.g. none_6.7kPa,BG1_6.7kPa (default: all of the paper's)")
    _add_test_settings(c)
    c.add_argument("--out", required=True, help="output directory: one subdirectory per run")
    c.set_defaults(fn=cmd_campaign)
    r = sub.add_parser("report", help="figures and REPORT.md of a campaign directory, from its CSVs")
    r.add_argument("dir", help="the campaign's --out")
    r.set_defaults(fn=cmd_report)
    k = sub.add_parser("collect", help="copy a campaign's finished runs (small files and logs, no scenes) to a folder to "
                                       "report on and commit")
    k.add_argument("dir", help="the campaign's --out")
    k.add_argument("dest", help="the folder to copy them to (e.g. under examples/results/)")
    k.set_defaults(fn=cmd_collect)
    return ap


def main(argv):
    from ..procedures import subballast
    ap = parser()
    a = ap.parse_args(argv)
    if a.command in ("sample", "shear", "campaign") and a.preset not in subballast.PRESETS:
        ap.error(f"--preset {a.preset!r} is unknown: expected one of {', '.join(sorted(subballast.PRESETS))}")
    try:
        return a.fn(a)
    except (ValueError, FileNotFoundError, KeyError) as e:
        print(f"scripts/geogrid {a.command}: error: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:    # a run that failed (did not settle, blew up): no traceback, status 1
        print(f"scripts/geogrid {a.command}: failed: {e}", file=sys.stderr)
        return 1
