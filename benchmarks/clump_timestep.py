"""How YADE's GlobalStiffnessTimeStepper sees a clump's rotation, against the clump's own
rotational stiffness: on a saved scene (a shear run's prepared sample or checkpoint), for
every clump, the critical step of its rotation as the time stepper estimates it (each
member's contacts with ks r_member^2, about the member's centre, in the global axes, over
the clump's principal inertia) and as the contacts' stiffness gives it about the clump's
centre of mass (for each contact at branch vector d from the centre, normal n:
[d]x^T (kn n n^T + ks (1 - n n^T)) [d]x summed, in the clump's principal frame, its largest
frequency against the principal inertia); both with the time stepper's convention
sqrt(2) sqrt(1 / omega^2), before its safety factor. Prints the smallest of each over the
clumps, the stepper's translational one, and the clumps whose rotation the stepper
overestimates most. Reads the scene, writes nothing.

Run:  scripts/yade -j1 -n -x benchmarks/clump_timestep.py SCENE.yade.gz [TOP]
"""
import math
import os
import sys

import numpy as np
from yade import O


def skew(d):
    return np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]])


def main(path, top):
    if not os.path.exists(path):
        sys.exit(f"{path} not found: expected a YADE scene saved by a shear run")
    O.load(path)
    clumps = {b.id: b for b in O.bodies if b.isClump}
    k_true = {c: np.zeros((3, 3)) for c in clumps}
    k_rot_gsts = {c: np.zeros(3) for c in clumps}
    k_tr_gsts = {c: np.zeros(3) for c in clumps}
    for I in O.interactions:
        if not I.isReal or I.phys.normalForce.squaredNorm() == 0:   # as the time stepper
            continue
        n = np.array(I.geom.normal)
        kn, ks = I.phys.kn, I.phys.ks
        kc = kn * np.outer(n, n) + ks * (np.eye(3) - np.outer(n, n))
        p = np.array(I.geom.contactPoint)
        for i, r in ((I.id1, I.geom.refR1), (I.id2, I.geom.refR2)):
            b = O.bodies[i]
            if not b.isClumpMember:
                continue
            c = b.clumpId
            a = skew(p - np.array(O.bodies[c].state.pos))
            k_true[c] += a.T @ kc @ a
            k_rot_gsts[c] += ks * np.array([n[1] ** 2 + n[2] ** 2, n[0] ** 2 + n[2] ** 2, n[0] ** 2 + n[1] ** 2]) * r * r
            k_tr_gsts[c] += (kn - ks) * n ** 2 + ks
    rows = []
    for c, b in clumps.items():
        if not k_tr_gsts[c].any():
            continue
        st = b.state
        inertia = np.array(st.inertia)
        rot = np.array(st.ori.toRotationMatrix())           # principal frame -> global
        kp = rot.T @ k_true[c] @ rot
        m_half = np.diag(1 / np.sqrt(inertia))
        w2 = max(np.linalg.eigvalsh(m_half @ kp @ m_half).max(), 0)
        dt_rot_true = math.sqrt(2 / w2) if w2 > 0 else math.inf
        with np.errstate(divide="ignore"):
            dt_rot_gsts = math.sqrt(2 * min(inertia[k] / k_rot_gsts[c][k] if k_rot_gsts[c][k] > 0 else math.inf
                                            for k in range(3)))
        dt_tr = math.sqrt(2 * st.mass / k_tr_gsts[c].max())
        rows.append((dt_rot_true, dt_rot_gsts, dt_tr, c, len(b.shape.members)))
    true_min = min(r[0] for r in rows)
    gsts_min = min(min(r[1], r[2]) for r in rows)
    print(f"{path}: {len(rows)} clumps in contact")
    print(f"  smallest rotational step about the clump's centre: {true_min:.3g} s")
    print(f"  smallest step as GlobalStiffnessTimeStepper estimates it (rotation {min(r[1] for r in rows):.3g} s, "
          f"translation {min(r[2] for r in rows):.3g} s): {gsts_min:.3g} s, {gsts_min / true_min:.2f} x the rotational one")
    ratios = np.array([r[1] / r[0] for r in rows])
    print(f"  per clump, the stepper's rotational step over the clump's: median {np.median(ratios):.2f}, "
          f"95th percentile {np.percentile(ratios, 95):.2f}, largest {ratios.max():.2f}")
    for r in sorted(rows)[:top]:
        print(f"  clump {r[3]} ({r[4]} spheres): rotation {r[0]:.3g} s about its centre, {r[1]:.3g} s as the stepper "
              f"sees it; translation {r[2]:.3g} s")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 8)
    sys.stdout.flush()
    os._exit(0)
