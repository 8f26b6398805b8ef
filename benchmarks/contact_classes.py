"""Which grains hold the contacts of a sheared sample: the grain contacts of a shear run's
last checkpoint by the size class of their two grains (finer than d50, the grains that the
small-grain mass scaling makes heavier, or d50 and coarser), each class's coordination (the
share of grains with no contact, one, four or more) and velocity fluctuation (a grain's
velocity less the mean velocity of the grains in its horizontal slice, one d50 thick), and
the normal force each class of contact carries. Run it on runs of one prepared sample that differ in one lever to
see where the contacts that a lever loses were.

Run:  scripts/yade -n -x benchmarks/contact_classes.py DIR [DIR ...] [--json OUT]
      DIR: a shear run's directory (state.json and checkpoint.yade.gz, as
      `scripts/geogrid shear ... --checkpoint-mm 2 --out DIR` writes them; the checkpoint
      is the last one saved, at the end of a finished run).
Prints one block per run; --json writes the figures as {run name: {...}}.
"""
import json
import os
import sys

import numpy as np
from yade import O

from yade_geogrid.procedures import shearbox as sb
from yade_geogrid.analysis.run_folder import RunFolder

CLASSES = ("coarse-coarse", "coarse-fine", "fine-fine")


def contact_classes(run_dir):
    state = RunFolder(run_dir).read_state()
    sb.load_scene(os.path.join(run_dir, "checkpoint.yade.gz"))
    d50 = state.d50_m
    fine = {c: d < d50 for c, d in zip(state.clump_ids, state.sizes_m)}
    count = dict.fromkeys(CLASSES, 0)
    force = dict.fromkeys(CLASSES, 0.0)
    z = dict.fromkeys(fine, 0)
    for i in O.interactions:
        if not i.isReal:
            continue
        c1, c2 = O.bodies[i.id1].clumpId, O.bodies[i.id2].clumpId
        if c1 not in fine or c2 not in fine:
            continue
        fn = i.phys.normalForce.norm()
        if not fn > 0:
            continue
        k = CLASSES[int(fine[c1]) + int(fine[c2])]
        count[k] += 1
        force[k] += fn
        z[c1] += 1
        z[c2] += 1
    # velocity fluctuations: less the mean velocity of the grains' slice of height d50
    ids = list(fine)
    pos = np.array([O.bodies[c].state.pos[2] for c in ids])
    vel = np.array([tuple(O.bodies[c].state.vel) for c in ids])
    slab = np.floor((pos - pos.min()) / d50).astype(int)
    mean = np.zeros((slab.max() + 1, 3))
    for k in range(slab.max() + 1):
        if np.any(slab == k):
            mean[k] = vel[slab == k].mean(axis=0)
    fluct = dict(zip(ids, np.linalg.norm(vel - mean[slab], axis=1)))
    out = dict(iteration=O.iter, shear_displacement_mm=state.recorder["last_m"] * 1e3,
               contacts=count, normal_force_N=force, grains={})
    for label, is_fine in (("fine", True), ("coarse", False)):
        ids = [c for c in fine if fine[c] == is_fine]
        zz = np.array([z[c] for c in ids])
        speed = np.array([fluct[c] for c in ids])
        out["grains"][label] = dict(n=len(ids), mean_contacts=float(zz.mean()), share_none=float(np.mean(zz == 0)),
                                    share_one=float(np.mean(zz == 1)), share_four_or_more=float(np.mean(zz >= 4)),
                                    median_fluctuation_m_s=float(np.median(speed)),
                                    p90_fluctuation_m_s=float(np.percentile(speed, 90)))
    return out


def main(argv):
    json_out = None
    if "--json" in argv:
        k = argv.index("--json")
        json_out = argv[k + 1]
        argv = argv[:k] + argv[k + 2:]
    if not argv:
        raise SystemExit(__doc__)
    for d in argv:
        for f in ("state.json", "checkpoint.yade.gz"):
            if not os.path.isfile(os.path.join(d, f)):
                raise SystemExit(f"contact_classes.py: {os.path.join(d, f)} not found: expected a shear run's directory")
    res = {}
    for d in argv:
        r = res[os.path.basename(os.path.normpath(d))] = contact_classes(d)
        print(f"{d}: iteration {r['iteration']}, shear {r['shear_displacement_mm']:.1f} mm")
        total = sum(r["contacts"].values())
        for k in CLASSES:
            print(f"  {k:14s} contacts {r['contacts'][k]:6d} ({r['contacts'][k] / total:5.1%})  "
                  f"sum of normal forces {r['normal_force_N'][k]:9.1f} N")
        for label, g in r["grains"].items():
            print(f"  {label:6s} grains {g['n']:5d}: contacts per grain {g['mean_contacts']:.2f}, none "
                  f"{g['share_none']:.1%}, one {g['share_one']:.1%}, four or more {g['share_four_or_more']:.1%}; "
                  f"velocity fluctuation median {g['median_fluctuation_m_s'] * 1e3:.2f} mm/s, "
                  f"90 % {g['p90_fluctuation_m_s'] * 1e3:.2f} mm/s")
    if json_out:
        with open(json_out, "w") as fh:
            json.dump(res, fh, indent=1)


main(sys.argv[1:])
