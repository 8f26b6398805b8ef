"""The windowed figures of shear tests of one prepared sample run with different settings:
each argument a run folder (results.csv, summary.json). Prints a Markdown table and the
standard deviation of the mean tau/sigma_n over eps_s = 2-10 % across the runs.

  PYTHONPATH=py python3 benchmarks/results/same_sample/compare.py RUN [RUN ...]
"""
import json
import os
import sys

import numpy as np

from yade_geogrid.analysis import records

means = []
print("| run | time stepper | step [s] | prepared gamma [kN/m^3] | peak tau/sigma_n (eps_s) | mean tau/sigma_n, eps_s 2-10 % | eps_n at 10 % |")
print("|---|---|---|---|---|---|---|")
for d in sys.argv[1:]:
    f = records.shear_figures(records.read_csv(os.path.join(d, "results.csv")))
    with open(os.path.join(d, "summary.json")) as fh:
        s = json.load(fh)
    lev = s["levers"]
    means.append(f["mean_stress_ratio_2_10"])
    print(f"| {d} | {lev.get('time_stepper', 'GlobalStiffnessTimeStepper')} | "
          f"{lev['timestep_s']:.4g} | {s['sample']['unit_weight_kN_per_m3']:.3f} | {f['peak_stress_ratio']:.3f} "
          f"({100 * f['shear_strain_at_peak']:.2f} %) | {f['mean_stress_ratio_2_10']:.3f} | {100 * f['normal_strain_at_10pct']:.2f} % |")
print(f"\nmean tau/sigma_n over eps_s = 2-10 %: sd across the {len(means)} runs {np.std(means, ddof=1):.4f}")
