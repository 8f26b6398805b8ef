"""Run-time overhead of the fabric and polar-histogram recorders on a large scene.

Run:  scripts/yade -n -x benchmarks/recorder_overhead.py [n_spheres] [steps] [period]
      (default: 50,000 spheres, 3,000 steps, both recorders every 1,000 steps)

The scene is a jittered cubic lattice of slightly overlapping 1 mm spheres (about six
contacts each, ~150,000 contacts) relaxing with local damping and no gravity, so every
step computes real contacts and the recorders see real forces. The same run is timed
without and with a FabricTensorRecorder and a PolarHistogramRecorder writing to CSV files
every `period` steps. Printed: the wall time of both runs, their ratio, and the recorders'
own time from O.timingEnabled as a share of the run, which is the overhead without the
noise of the machine.
"""
import math
import os
import random
import sys
import tempfile

from yade import O, utils

from yade_geogrid.scene import bonds, materials
from yade_geogrid.procedures import micromechanics as mm
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))   # under `yade -x`, __file__ is yade's own
from timing import timed_steps  # noqa: E402

n_target = int(sys.argv[1]) if len(sys.argv) > 1 else 50000
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 3000
period = int(sys.argv[3]) if len(sys.argv) > 3 else 1000
R = 1e-3


def build(with_recorders, out_dir):
    O.reset()
    side = int(round(n_target ** (1 / 3)))
    mat = O.materials.append(materials.make_material(materials.SUBBALLAST.replace(kn_N_m=1e6, ks_N_m=5e5)))
    rnd = random.Random(1)
    spacing = 1.96 * R
    for i in range(side):
        for j in range(side):
            for k in range(side):
                c = tuple(spacing * v + 0.02 * R * rnd.uniform(-1, 1) for v in (i, j, k))
                O.bodies.append(utils.sphere(c, R, material=mat))
    extra = []
    if with_recorders:
        extra = [mm.fabric_recorder(os.path.join(out_dir, "fabric.csv"), period),
                 mm.polar_recorder(os.path.join(out_dir, "polar.csv"), period)]
    O.engines = bonds.engines(damping=0.7)
    O.engines = O.engines + extra
    O.dt = 0.2 * math.sqrt(O.bodies[0].state.mass / 1e6)
    O.step()  # contacts created
    return len(O.bodies), sum(1 for I in O.interactions if I.isReal), extra


def timed(with_recorders, out_dir):
    n, contacts, rec = build(with_recorders, out_dir)
    O.timingEnabled = True
    wall = timed_steps(steps)
    own = sum(e.execTime for e in rec) * 1e-9
    calls = [e.execCount for e in rec]
    O.timingEnabled = False
    return n, contacts, wall, own, calls


with tempfile.TemporaryDirectory() as d:
    n, contacts, base, _, _ = timed(False, d)
    _, _, rec, own, calls = timed(True, d)
print(f"scene: {n} spheres, {contacts} contacts, {steps} steps, recorders every {period} steps "
      f"(calls per recorder: {calls}), OMP threads {O.numThreads}")
print(f"wall time without recorders {base:.2f} s, with {rec:.2f} s: ratio {rec / base:.4f}")
print(f"recorders' own time {own:.3f} s = {100 * own / rec:.2f} % of the run "
      f"({1000 * own / max(sum(calls), 1):.1f} ms per call)")
