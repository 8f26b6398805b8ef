"""A sample on its own (`scripts/geogrid sample`): built in a fresh box and written with its
sieve table, summary and gradation figure."""
import json
import os

from ..analysis import plots
from ..procedures import subballast


def make_sample(p: subballast.SamplePreset, seed, out_dir, geometry=None, progress=True):
    """Build a sample in a fresh scene and write out_dir/{sample.yade.gz, sample.json,
    summary.json, sieve.csv, gradation.png}. Returns the summary dict."""
    from yade import O
    from ..procedures import preparation, shearbox as sb
    O.reset()
    box = sb.build_box(geometry or sb.BoxGeometry())
    sample = preparation.build_sample(box, p, seed=seed, progress=progress)
    rows = subballast.sieve_rows(sample, p.curve)
    summary = dict(sample.summary)
    summary["sieve_mm_generated_target_percent"] = rows
    summary["shapes"] = subballast.shape_table(p.spheres_per_clump)
    sample.summary = summary
    subballast.save_sample(box, sample, out_dir)
    with open(os.path.join(out_dir, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    with open(os.path.join(out_dir, "sieve.csv"), "w") as fh:
        fh.write("sieve_mm,generated_passing_percent,target_passing_percent\n")
        for r in rows:
            fh.write("%.4g,%.4f,%.4f\n" % r)
    plots.gradation_curves(rows, p.curve, os.path.join(out_dir, "gradation.png"),
                           title=f"preset {p.name}, seed {seed}: {summary['n_clumps']} clumps")
    if progress:
        print(f"sample written to {out_dir}: unit weight {summary['unit_weight_kN_per_m3']:.2f} kN/m^3 "
              f"(target {subballast.TARGET_UNIT_WEIGHT_KN_M3}), porosity {summary['porosity']:.3f}, {summary['seconds']:.0f} s",
              flush=True)
    return summary
