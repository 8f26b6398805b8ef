"""A shear test's records and the figures read off them, with numpy alone (no YADE): the
summary, the campaign's report and the quasi-static protocol all take their figures from here.

- read_csv: rows of a record (results.csv, fabric.csv: comment lines skipped) as dicts of floats;
- read_shear_record: a results.csv's rows, a grid test's written before the shear force
  counted the grid's anchors given them from the box's momentum balance;
- shear_figures: of a results.csv's rows, the peak tau/sigma_n and eps_s at it, the mean
  tau/sigma_n over eps_s = 2-10 % (the 1-mm rows in that window) and eps_n at eps_s = 10 %
  (interpolated between the rows; a record that stops short gives its last value, flagged);
- mean_grain_contacts: of a fabric.csv's rows, the mean contact count during shear;
- tensile_figures: of a grid tensile test's rows (tensile.csv), the tension at 2 and 5 %
  strain, the peak and the clamps' force mismatch up to it;
- micromechanics_figures: what a run's summary states of its snapshots' micromechanics;
- the snapshots' records: read_fabric, read_polar (the C++ recorders' CSVs), ForceProfile
  (force_profile_<pct>.csv) and BondStrains (grid_strain_<pct>.csv.gz), which
  micromechanics writes from a scene.

A strain counts as reached when the record comes within STRAIN_TOLERANCE of it (a 30 mm
record of a 300 mm box ends at eps_s = 0.1 to round-off, either side).
"""
import csv
import math
import os
from dataclasses import dataclass

import numpy as np

#: eps_s of a shear test's snapshots (paraview, polar histogram, force profile, grid strain) [-]
SNAPSHOT_STRAINS = (0.0, 0.05, 0.10)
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


def read_shear_record(path):
    """The rows of a results.csv (read_csv). A grid test's record without the anchor_force_N
    column (written before the shear force counted the force the grid carries to its secured
    spheres) has it restored from the momentum balance of sample and grid: the moving half's
    drive = fixed half + plate + anchors + the sample's rate of change of momentum, which
    the record's means over each row leave small once the moving half's velocity is steady
    (within 2 % of the drive in tests/py/test_campaign.py) - so the row's shear force becomes the drive,
    its stresses and stress ratio with it, and the row is marked anchors_from_balance = 1.
    Only where the shear damping was 0 (the run's summary.json): local damping on the grains
    would be a drag in the drive. A grid test is one whose summary.json counts grid spheres."""
    rows = read_csv(path)
    if not rows or "anchor_force_N" in rows[0]:
        return rows
    summary = os.path.join(os.path.dirname(path), "summary.json")
    if not os.path.exists(summary):
        return rows
    import json
    with open(summary) as fh:
        s = json.load(fh)
    if not s.get("n_grid_spheres"):
        return rows
    if s.get("shear_damping", 0.0) != 0.0:
        raise ValueError(f"{path}: a grid test's record without anchor_force_N, sheared with damping "
                         f"{s['shear_damping']}: expected 0 to restore the anchors' force from the balance")
    for r in rows:
        drive, shear = r["moving_half_force_N"], r["shear_force_N"]
        if shear != 0.0:
            for k in ("shear_stress_kPa", "shear_stress_corrected_kPa", "stress_ratio"):
                r[k] *= drive / shear
        r["anchor_force_N"] = drive - shear
        r["shear_force_N"] = drive
        r["anchors_from_balance"] = 1.0
    return rows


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


def tension_at(strain, tension, eps):
    """Tension at strain `eps` by linear interpolation of a tensile record (None beyond its end)."""
    s, t = np.asarray(strain, float), np.asarray(tension, float)
    if len(s) == 0 or eps > s[-1]:
        return None
    return float(np.interp(eps, s, t))


def tensile_figures(rows):
    """The figures of a grid tensile test's rows (tensile.csv: strain, tension_kN_per_m,
    fixed_clamp_kN_per_m, moving_clamp_kN_per_m): tension_at_2pct_kN_per_m and
    tension_at_5pct_kN_per_m (None beyond the record), peak_kN_per_m and strain_at_peak, and
    clamp_force_mismatch, max |F_fixed - F_moving| over the rows up to and including the peak
    divided by the peak tension (quasi-static: both clamps carry the same force; the rows
    after the peak, where the specimen snaps, do not count)."""
    if not rows:
        raise ValueError("a tensile record without rows: expected at least one")
    strain = [r["strain"] for r in rows]
    tension = np.array([r["tension_kN_per_m"] for r in rows])
    gap = np.abs(np.array([r["fixed_clamp_kN_per_m"] - r["moving_clamp_kN_per_m"] for r in rows]))
    k = int(np.argmax(tension))
    return dict(tension_at_2pct_kN_per_m=tension_at(strain, tension, 0.02),
                tension_at_5pct_kN_per_m=tension_at(strain, tension, 0.05),
                peak_kN_per_m=float(tension[k]), strain_at_peak=float(strain[k]),
                clamp_force_mismatch=float(gap[:k + 1].max() / tension[k]) if tension[k] > 0 else 0.0)


@dataclass
class ForceProfile:
    """Mean contact-force magnitude |F_n + F_s| in horizontal slices."""
    z_bottom_m: np.ndarray      # lower edge of each slice [m]
    z_top_m: np.ndarray         # upper edge [m]
    mean_force_N: np.ndarray    # NaN for a slice without contact
    n_contacts: np.ndarray      # contacts whose contact point lies in the slice [-]

    @property
    def z_centre_m(self):
        return 0.5 * (self.z_bottom_m + self.z_top_m)

    def to_csv(self, path):
        np.savetxt(path, np.column_stack([self.z_bottom_m, self.z_top_m, self.mean_force_N, self.n_contacts]),
                   delimiter=",", header="z_bottom_m,z_top_m,mean_force_N,n_contacts", comments="", fmt="%.10g")

    @classmethod
    def read_csv(cls, path):
        d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return cls(d[:, 0], d[:, 1], d[:, 2], d[:, 3].astype(int))


def read_fabric(path):
    """Rows of a FabricTensorRecorder CSV as a dict of arrays keyed by column name."""
    d = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    return {k: np.atleast_1d(d[k]) for k in d.dtype.names}


def read_polar(path):
    """Snapshots of a PolarHistogramRecorder CSV, in file order: a list of dicts with
    'iteration', 'shear_strain', 'n_contacts', 'theta_min_deg', 'bin_width_deg', 'counts',
    'mean_normal_force_N', 'anisotropy', 'principal_direction_deg', 'force_anisotropy',
    'force_principal_direction_deg'."""
    d = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    snaps = []
    start = 0
    its = d["iteration"]
    for k in range(1, len(d) + 1):
        if k == len(d) or its[k] != its[start] or d["theta_min_deg"][k] == 0:
            rows = d[start:k]
            first = rows[0]
            snaps.append({
                "iteration": int(first["iteration"]), "shear_strain": float(first["shear_strain"]),
                "n_contacts": int(first["n_contacts"]), "theta_min_deg": rows["theta_min_deg"].copy(),
                "bin_width_deg": float(first["theta_max_deg"] - first["theta_min_deg"]),
                "counts": rows["count"].copy(), "mean_normal_force_N": rows["mean_normal_force_N"].copy(),
                "anisotropy": float(first["anisotropy"]), "principal_direction_deg": float(first["principal_direction_deg"]),
                "force_anisotropy": float(first["force_anisotropy"]),
                "force_principal_direction_deg": float(first["force_principal_direction_deg"]),
            })
            start = k
    return snaps


@dataclass
class BondStrains:
    """Axial strain of every bond (or broken bond still in contact) of the grid, on the grid's
    plane: midpoints and directions in the reference state."""
    id1: np.ndarray
    id2: np.ndarray
    midpoint_m: np.ndarray   # (M, 3) reference midpoints
    direction: np.ndarray    # (M, 3) unit reference directions
    length_m: np.ndarray     # reference centre distances
    strain: np.ndarray       # (|d| - |d0|) / |d0|, extension positive [-]

    @property
    def maximum(self):
        return float(np.max(self.strain)) if len(self.strain) else math.nan

    def to_csv(self, path):
        """Write the bonds as CSV, gzip-compressed when path ends in .gz (numpy does it).
        Positions and lengths to 1e-7 relative (0.03 um in a 0.3 m box), directions to 1e-5
        (the map only needs a bond's orientation), strains to 7 significant digits. On the
        test suite's TG3 bonds that is 0.28 x the size of the earlier 10-digit plain CSV."""
        cols = [self.id1, self.id2, *self.midpoint_m.T, *self.direction.T, self.length_m, self.strain]
        fmt = ["%d", "%d", "%.7g", "%.7g", "%.7g", "%.5f", "%.5f", "%.5f", "%.7g", "%.7g"]
        np.savetxt(path, np.column_stack(cols), delimiter=",", comments="", fmt=fmt,
                   header="id1,id2,x_m,y_m,z_m,dir_x,dir_y,dir_z,length_m,axial_strain")

    @classmethod
    def read_csv(cls, path):
        d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return cls(d[:, 0].astype(int), d[:, 1].astype(int), d[:, 2:5], d[:, 5:8], d[:, 8], d[:, 9])

    @property
    def average(self):
        """Length-weighted mean: each bond stands for the rib length it spans."""
        return float(np.average(self.strain, weights=self.length_m)) if len(self.strain) else math.nan


def micromechanics_figures(run, state):
    """What a run's summary states of the micromechanics at the snapshots (eps_s = 0, 5, 10 %), keyed
    by the strain in per cent ('0', '5', '10'; a snapshot the run has not reached is left out):
    - force_principal_direction_deg: theta_r of the contact forces (polar.csv's snapshots),
    - layer_mean_contact_force_N: layer_forces at the snapshot,
    - grid_strain_pct (reinforced runs, at 5 and 10 %): the maximum and the length-weighted
      mean axial strain of the grid's bonds, in %.
    run: the run's RunFolder; state: its RunState."""
    pcts = [int(round(100 * e)) for e in SNAPSHOT_STRAINS]
    done = [p for p in pcts if p in state.snapshots]
    snaps = read_polar(run.polar_csv) if os.path.exists(run.polar_csv) else []
    out = dict(force_principal_direction_deg={str(p): s["force_principal_direction_deg"] for p, s in zip(done, snaps)},
               layer_mean_contact_force_N=dict(state.layer_forces))
    if state.grid_ids:
        strains = {}
        for p in (5, 10):
            path = run.grid_strain_csv(p)
            if p in done and os.path.exists(path):
                b = BondStrains.read_csv(path)
                strains[str(p)] = dict(max=100 * b.maximum, mean=100 * b.average)
        out["grid_strain_pct"] = strains
    return out
