"""A shear test's records and the figures read off them, with numpy alone (no YADE): the
summary, the campaign's report and the quasi-static protocol all take their figures from here.

- read_csv: rows of a record (results.csv, fabric.csv: comment lines skipped) as dicts of floats;
- shear_figures: of a results.csv's rows, the peak tau/sigma_n and eps_s at it, the mean
  tau/sigma_n over eps_s = 2-10 % (the 1-mm rows in that window) and eps_n at eps_s = 10 %
  (interpolated between the rows; a record that stops short gives its last value, flagged);
- mean_grain_contacts: of a fabric.csv's rows, the mean contact count during shear.

A strain counts as reached when the record comes within STRAIN_TOLERANCE of it (a 30 mm
record of a 300 mm box ends at eps_s = 0.1 to round-off, either side).
"""
import csv

import numpy as np

#: eps_s window of the mean tau/sigma_n [-]
WINDOW = (0.02, 0.10)
#: eps_s at which eps_n is read [-]
EPS_N_AT = 0.10
STRAIN_TOLERANCE = 1e-6


def read_csv(path):
    """Rows of a record CSV (lines starting with '#' skipped) as a list of dicts of floats."""
    with open(path) as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(lines)]


def shear_figures(rows, upto=EPS_N_AT):
    """The figures of a shear record's rows (results.csv): peak_stress_ratio and
    shear_strain_at_peak (the highest row of the whole record), mean_stress_ratio_2_10 (over
    eps_s = 2 % to min(10 %, upto); nan when no row lies in it), normal_strain_at_10pct (at
    `upto`, or at the record's end when it stops short), reached_10pct, final_shear_strain."""
    if not rows:
        raise ValueError("a shear record without rows: expected at least the row at eps_s = 0")
    es = np.array([r["shear_strain"] for r in rows])
    ratio = np.array([r["stress_ratio"] for r in rows])
    en = np.array([r["normal_strain"] for r in rows])
    k = int(np.argmax(ratio))
    lo, hi = WINDOW[0], min(WINDOW[1], upto)
    win = (es >= lo - STRAIN_TOLERANCE) & (es <= hi + STRAIN_TOLERANCE)
    reached = bool(es[-1] >= upto - STRAIN_TOLERANCE)
    return dict(peak_stress_ratio=float(ratio[k]), shear_strain_at_peak=float(es[k]),
                mean_stress_ratio_2_10=float(ratio[win].mean()) if win.any() else float("nan"),
                normal_strain_at_10pct=float(np.interp(min(upto, es[-1]), es, en)),
                reached_10pct=reached, final_shear_strain=float(es[-1]))


def mean_grain_contacts(fabric_rows, upto=EPS_N_AT):
    """Mean n_contacts of a fabric record's rows during shear (0 < eps_s <= upto); nan when
    there is none."""
    nc = [r["n_contacts"] for r in fabric_rows if 0 < r["shear_strain"] <= upto + STRAIN_TOLERANCE]
    return float(np.mean(nc)) if nc else float("nan")
