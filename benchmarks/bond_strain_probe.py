"""Where a grid's largest bond strains come from: on a saved scene of a reinforced shear test
(a run folder's checkpoint or prepared scene), each bond's axial strain against the run's
reference positions, beside the loads on its two spheres, for the most strained bonds and
over the whole sheet.

For each bond (a bonded pair of grid spheres) it reports its mid-point, its direction in plan
(degrees from the shear direction x), its axial strain
(centre distance / reference distance - 1), its bond force (F̄n, |F̄s|, |M̄b|), whether one of
its spheres is secured (horizontal translations blocked at the box's walls), the distance of
its mid-point from the nearest side wall, and the largest force a grain contact puts on
either sphere. Beside the strain it prints the strain that force alone would give the bond
in pure tension, F / (k̄n Ā l0): the order of magnitude of a rib loaded by one grain. Then
the bonds broken so far: the law's counts, and the bonds of the run's eps_s = 0 strain file
that the scene no longer holds, where they were.

Run:  scripts/yade -n -x benchmarks/bond_strain_probe.py RUN_DIR [--scene FILE] [--top N]
          [--json OUT]
  RUN_DIR  a reinforced shear run's folder (grid_reference.npz; the scene: checkpoint.yade.gz
           by default, copied before it is read, since a running test rewrites it)
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile

import numpy as np

from yade import O
from yade.wrapper import InteractionLoop
from yade_geogrid.analysis.run_folder import RunFolder
from yade_geogrid.procedures import micromechanics as mm, shearbox as sb


def load_copy(path):
    """Load a copy of a saved scene (and its sidecar), so that a running test may go on
    rewriting the original."""
    tmp = tempfile.mkdtemp(prefix="bond_probe_")
    dst = os.path.join(tmp, os.path.basename(path))
    shutil.copy(path + ".json", dst + ".json")
    shutil.copy(path, dst)
    try:
        return sb.load_scene(dst)
    finally:
        shutil.rmtree(tmp)


def grain_forces(grid_ids):
    """Per grid sphere: the largest |F| of a contact with a body outside the grid (grains,
    walls) [N], and the number of such contacts."""
    grid = set(grid_ids)
    fmax = dict.fromkeys(grid_ids, 0.0)
    count = dict.fromkeys(grid_ids, 0)
    for I in O.interactions:
        if not I.isReal:
            continue
        for mine, other in ((I.id1, I.id2), (I.id2, I.id1)):
            if mine in grid and other not in grid:
                f = math.sqrt(float(I.phys.normalForce.squaredNorm() + I.phys.shearForce.squaredNorm()))
                fmax[mine] = max(fmax[mine], f)
                count[mine] += 1
    return fmax, count


def bonds(ref):
    """The bonds of the scene with their strain and loads, as a dict of numpy arrays."""
    index = {int(i): k for k, i in enumerate(ref.ids)}
    rows = []
    for I in O.interactions:
        if not I.isReal or getattr(I.phys, "pbState", 0) != 3:
            continue
        if I.id1 in index and I.id2 in index:
            p = I.phys
            rows.append((I.id1, I.id2, p.pbNormalForce, p.pbShearForce.norm(), p.pbBendingMoment.norm(),
                         math.pi * p.pbRadius ** 2 * p.pbKn))
    a = np.array(rows, dtype=float)
    i1, i2 = a[:, 0].astype(int), a[:, 1].astype(int)
    k1 = np.array([index[i] for i in i1])
    k2 = np.array([index[i] for i in i2])
    cur = np.array([tuple(O.bodies[int(i)].state.pos) for i in ref.ids], dtype=float)
    l0 = np.linalg.norm(ref.positions_m[k2] - ref.positions_m[k1], axis=1)
    strain = np.linalg.norm(cur[k2] - cur[k1], axis=1) / l0 - 1
    mid = 0.5 * (ref.positions_m[k1] + ref.positions_m[k2])
    d0 = ref.positions_m[k2] - ref.positions_m[k1]
    plan_deg = np.degrees(np.arctan2(np.abs(d0[:, 1]), np.abs(d0[:, 0])))   # 0: along x (the shear), 90: along y
    return dict(id1=i1, id2=i2, mid=mid, l0=l0, plan_deg=plan_deg, strain=strain, Fn=a[:, 2], Fs=a[:, 3], Mb=a[:, 4], kA=a[:, 5])


def broken(ref, g):
    """The grid's broken bonds still held as interactions (pbState 1: in tension, 2: in
    shear): (state, x [m], y [m], distance of the mid-point from the nearest side wall [m])."""
    grid = {int(i) for i in ref.ids}
    out = []
    for I in O.interactions:
        s = getattr(I.phys, "pbState", 0) if I.phys is not None else 0
        if s in (1, 2) and I.id1 in grid and I.id2 in grid:
            m = 0.5 * (O.bodies[I.id1].state.pos + O.bodies[I.id2].state.pos)
            out.append((s, m[0], m[1], min(m[0], g.length_m - m[0], m[1], g.width_m - m[1])))
    return out


def lost_bonds(run, held, g):
    """Bonds of the run's first bond-strain file (eps_s = 0) that the scene no longer holds:
    (x [m], y [m], distance from the nearest side wall [m], direction in plan [deg from x]) at
    their reference mid-points."""
    path = run.grid_strain_csv(0)
    if not os.path.exists(path):
        return None
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    now = set(zip(held["id1"].tolist(), held["id2"].tolist()))
    out = []
    for row in a:
        i, j = int(row[0]), int(row[1])
        if (i, j) not in now and (j, i) not in now:
            x, y = row[2], row[3]
            out.append((x, y, min(x, g.length_m - x, y, g.width_m - y), math.degrees(math.atan2(abs(row[6]), abs(row[5])))))
    return out


def rank_correlation(x, y):
    """Spearman's rank correlation (no ties handling needed for continuous figures)."""
    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    return float(np.corrcoef(rx, ry)[0, 1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--scene", help="scene file (default: the run folder's checkpoint)")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--json", help="write the figures here as well")
    a = ap.parse_args()
    run = RunFolder(a.run_dir)
    scene = a.scene or run.checkpoint_scene
    for p in (run.grid_reference, scene):
        if not os.path.exists(p):
            sys.exit(f"{p} not found: expected a reinforced shear run's folder with a saved scene")
    if a.top < 1:
        sys.exit(f"--top {a.top} is invalid: expected an integer >= 1")
    box = load_copy(scene)
    ref = mm.GridReference.load(run.grid_reference)
    g = box.geometry
    start_x = run.read_state().recorder["start_x"] if run.has_state() else math.nan
    shear_mm = (O.bodies[box.moving[0]].state.pos[0] - start_x) * 1000
    b = bonds(ref)
    fmax, count = grain_forces([int(i) for i in ref.ids])
    secured = {i for i in map(int, ref.ids) if "x" in O.bodies[i].state.blockedDOFs}
    fb = np.array([max(fmax[i], fmax[j]) for i, j in zip(b["id1"], b["id2"])])
    sec = np.array([(i in secured) or (j in secured) for i, j in zip(b["id1"], b["id2"])])
    wall = np.minimum.reduce([b["mid"][:, 0], g.length_m - b["mid"][:, 0], b["mid"][:, 1], g.width_m - b["mid"][:, 1]])
    one_grain = fb / (b["kA"] * b["l0"])
    order = np.argsort(-np.abs(b["strain"]))
    print(f"scene {scene}: iteration {O.iter}, the moving half displaced {shear_mm:.2f} mm "
          f"(eps_s {shear_mm / (g.length_m * 1000) * 100:.2f} %)")
    print(f"{len(b['strain'])} bonds held, {len(secured)} secured spheres, "
          f"grid-sphere contacts with grains or walls {sum(count.values())}")
    q = np.percentile(np.abs(b["strain"]), [50, 90, 99, 99.9, 100]) * 100
    print("|axial strain| percentiles 50/90/99/99.9/100 [%]: " + " / ".join(f"{v:.3g}" for v in q))
    print(f"bond stiffness k̄n Ā [N/m]: {b['kA'].min():.3g} to {b['kA'].max():.3g}; grain-contact force on a bond's "
          f"spheres [N]: median {np.median(fb):.3g}, max {fb.max():.3g}")
    rho = rank_correlation(np.abs(b["strain"]), fb)
    print(f"rank correlation of |strain| with the largest contact force on its spheres: {rho:.3f}")
    print(f"{'x mm':>7} {'y mm':>7} {'to x deg':>8} {'wall mm':>7} {'secured':>7} {'strain %':>9} {'Fn N':>9} {'|Fs| N':>8} "
          f"{'|Mb| N mm':>9} {'F grain N':>9} {'F/(kA l0) %':>11}")
    top = []
    for k in order[:a.top]:
        row = dict(x_mm=b["mid"][k, 0] * 1000, y_mm=b["mid"][k, 1] * 1000, plan_deg=b["plan_deg"][k], wall_mm=wall[k] * 1000, secured=bool(sec[k]),
                   strain_pct=b["strain"][k] * 100, Fn_N=b["Fn"][k], Fs_N=b["Fs"][k], Mb_Nmm=b["Mb"][k] * 1000,
                   grain_force_N=fb[k], one_grain_strain_pct=one_grain[k] * 100)
        top.append(row)
        print(f"{row['x_mm']:7.1f} {row['y_mm']:7.1f} {row['plan_deg']:8.0f} {row['wall_mm']:7.1f} {str(row['secured']):>7} {row['strain_pct']:9.3f} "
              f"{row['Fn_N']:9.3g} {row['Fs_N']:8.3g} {row['Mb_Nmm']:9.3g} {row['grain_force_N']:9.3g} "
              f"{row['one_grain_strain_pct']:11.3g}")
    gone = broken(ref, g)
    laws = [f for e in O.engines if isinstance(e, InteractionLoop) for f in e.lawDispatcher.functors
            if hasattr(f, "brokenInTension")]
    n_t, n_s = sum(f.brokenInTension for f in laws), sum(f.brokenInShear for f in laws)
    print(f"the law's count of broken bonds (since the scene's law was made): {n_t} in tension, {n_s} in shear")
    print(f"broken bonds still held as contacts: {sum(1 for x in gone if x[0] == 1)} in tension, "
          f"{sum(1 for x in gone if x[0] == 2)} in shear" + "".join(
              f"; ({x[1] * 1000:.1f}, {x[2] * 1000:.1f}) mm, {x[3] * 1000:.1f} mm from a wall" for x in gone))
    lost = lost_bonds(run, b, g)
    if lost is not None:
        print(f"bonds of eps_s = 0 no longer held: {len(lost)}" + "".join(
            f"; ({x * 1000:.1f}, {y * 1000:.1f}) mm at {d:.0f} deg, {w * 1000:.1f} mm from a wall" for x, y, w, d in lost))
    near = wall < 0.02
    print(f"bonds within 20 mm of a side wall: {near.sum()}, their |strain| median {np.median(np.abs(b['strain'][near])) * 100:.3g} % "
          f"against {np.median(np.abs(b['strain'][~near])) * 100:.3g} % elsewhere; of the {a.top} largest, "
          f"{int(near[order[:a.top]].sum())} near a wall and {int(sec[order[:a.top]].sum())} at a secured sphere")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(dict(scene=scene, iteration=O.iter, shear_mm=shear_mm, n_bonds=len(b["strain"]),
                           strain_percentiles_pct=list(map(float, q)), rank_correlation=rho, top=top,
                           lost=None if lost is None else [dict(x_mm=x * 1000, y_mm=y * 1000, wall_mm=w * 1000, plan_deg=d)
                                                           for x, y, w, d in lost],
                           broken_by_law=dict(tension=int(n_t), shear=int(n_s)),
                           broken=[dict(state=int(x[0]), x_mm=x[1] * 1000, y_mm=x[2] * 1000, wall_mm=x[3] * 1000)
                                   for x in gone],
                           near_wall=dict(n=int(near.sum()), median_pct=float(np.median(np.abs(b['strain'][near])) * 100)),
                           elsewhere_median_pct=float(np.median(np.abs(b['strain'][~near])) * 100)), fh, indent=1)


main()
